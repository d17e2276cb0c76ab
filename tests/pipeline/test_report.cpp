// The run folder: written whole, refused when it exists, read back by read_run_folder with the same leaves.
#include <catch2/catch.hpp>
#include <fstream>
#include <nlohmann/json.hpp>

#include "foliate/core/errors.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/pipeline/report.hpp"
#include "foliate/pipeline/run_folder.hpp"
#include "test_support.hpp"

using namespace foliate;
namespace fs = std::filesystem;

namespace {

Foliation nested_spheres() {
  Foliation f;
  f.injection_point = Vec3(0.1, 0.2, 0.3);
  f.frame = Frame{f.injection_point, 2.0};
  f.input = make_sphere(1.0, 2, f.injection_point);
  for (int k = 0; k < 4; ++k) {
    Leaf leaf;
    leaf.index = k;
    leaf.step = 3 * k;
    leaf.mesh = make_sphere(1.0 - 0.2 * k, 2, f.injection_point);
    leaf.volume = enclosed_volume(leaf.mesh);
    f.leaves.push_back(leaf);
  }
  f.flow.converged = true;
  f.flow.stop_reason = StopReason::Sphericity;
  return f;
}

}  // namespace

TEST_CASE("a run folder round-trips through report.json and its leaf files", "[pipeline]") {
  const fs::path dir = test::scratch_dir("run_folder") / "run";
  const Foliation f = nested_spheres();
  RunOutputOptions out;
  out.input_name = "spheres";
  out.extra_report_json = R"({"same_triangulation": {"nesting_violations": 0}})";
  write_run(dir, f, FoliationOptions{}, out, 1.5);

  std::ifstream in(dir / "report.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  REQUIRE(j.at("schema") == 1);
  REQUIRE(j.at("leaves").size() == 4);
  REQUIRE(j.at("same_triangulation").at("nesting_violations") == 0);
  REQUIRE(j.at("timing").at("total_s") == 1.5);

  const RunFolder back = read_run_folder(dir);
  REQUIRE(back.input == "spheres");
  REQUIRE((back.injection_point - f.injection_point).norm() == 0);
  REQUIRE(back.leaves.size() == 4);
  for (std::size_t k = 0; k < 4; ++k) {
    REQUIRE(back.leaves[k].faces == f.leaves[k].mesh.faces);
    REQUIRE(back.volumes[k] == Approx(f.leaves[k].volume));
  }
  // An existing non-empty folder is refused, and left as it was.
  REQUIRE_THROWS_AS(write_run(dir, f, FoliationOptions{}, out, 1.5), OutputError);
  REQUIRE(read_run_folder(dir).leaves.size() == 4);
  REQUIRE_THROWS_AS(read_run_folder(dir.parent_path() / "nothing"), InputUnreadable);
}
