// The run folder: written whole, refused when it exists, read back by read_run_folder with the same leaves.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "foliate/core/errors.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/pipeline/foliation.hpp"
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

namespace {

/// The backticked names at the start of each table row of docs/report.md, and every backticked name in the
/// row of `row` (for the fields of the per-leaf and per-step objects).
std::vector<std::string> backticked(const std::string& text) {
  std::vector<std::string> out;
  for (std::size_t a = text.find('`'); a != std::string::npos; a = text.find('`', a + 1)) {
    const std::size_t b = text.find('`', a + 1);
    if (b == std::string::npos) break;
    out.push_back(text.substr(a + 1, b - a - 1));
    a = b;
  }
  return out;
}

bool is_name(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return std::islower(c) || c == '_'; });
}

}  // namespace

TEST_CASE("report.json of a real run has every field docs/report.md documents, and they agree", "[pipeline]") {
  FoliationOptions options;
  options.leaves = 5;
  options.simplify.target_faces = 400;  // below every leaf's faces: each carries `simplification`
  Interrupter never;
  const Foliation f = foliate_mesh(make_default_shape(3), options, never);
  const fs::path dir = test::scratch_dir("report_contract") / "run";
  write_run(dir, f, options, RunOutputOptions{}, 1.0);
  std::ifstream in(dir / "report.json");
  const nlohmann::json j = nlohmann::json::parse(in);

  std::ifstream doc_in(fs::path(FOLIATE_SOURCE_DIR) / "docs" / "report.md");
  REQUIRE(doc_in);
  int fields = 0;
  for (std::string line; std::getline(doc_in, line);) {
    if (line.rfind("| `", 0) != 0) continue;
    const std::size_t cell_end = line.find(" |", 2);
    const std::string names = line.substr(2, cell_end - 2), meaning = line.substr(cell_end + 2);
    for (std::string name : backticked(names)) {
      INFO("documented field " << name);
      ++fields;
      if (name == "error") {  // present exactly when the run ended on an error
        CHECK(j.contains("error") == (f.flow.stop_reason == StopReason::SolverError ||
                                      f.flow.stop_reason == StopReason::Interrupted));
        continue;
      }
      // Only for a file input (tests/cli), with --same-triangulation, for an input --repair changed (tests/cli,
      // tests/python's schema test), or for a stopped run (tests/cli, below).
      if (name == "input_sha256" || name == "same_triangulation" || name == "input_repair" || name == "stopped") {
        CHECK_FALSE(j.contains(name));
        continue;
      }
      const bool array = name.size() > 2 && name.substr(name.size() - 2) == "[]";
      if (array) name = name.substr(0, name.size() - 2);
      const std::size_t dot = name.find('.');
      const nlohmann::json& value = dot == std::string::npos ? j.at(name) : j.at(name.substr(0, dot)).at(name.substr(dot + 1));
      if (!array) continue;
      REQUIRE(value.is_array());
      if (name == "surgeries") continue;  // its fields are checked where surgeries happen (tests/fem)
      REQUIRE(!value.empty());
      // Every plain name of the row is a field of each entry, or of its `nesting`, `containment` or
      // `simplification` object;
      // the names after "from leaf 1 on" only from leaf 1 on, `failure` only where a leaf still crosses, and
      // names of other top-level fields (`surgeries`) are references.
      const std::size_t later = meaning.find("from leaf 1 on");
      for (std::size_t k = 0; k < value.size(); ++k) {
        const std::string names_here = k == 0 ? meaning.substr(0, later) : meaning;
        for (const std::string& field : backticked(names_here)) {
          if (!is_name(field) || field == "failure" || j.contains(field)) continue;
          const nlohmann::json& e = value[k];
          const bool found = e.contains(field) || (e.contains("nesting") && e["nesting"].contains(field)) ||
                             (e.contains("containment") && e["containment"].contains(field)) ||
                             (e.contains("simplification") && e["simplification"].contains(field));
          INFO(name << "[" << k << "]." << field);
          CHECK(found);
        }
      }
    }
  }
  CHECK(fields >= 25);

  // The figures agree with each other and with the run.
  REQUIRE(j.at("converged") == f.flow.converged);
  REQUIRE(j.at("steps") == j.at("flow_steps").back().at("step"));
  CHECK(j.at("metrics").at("final_sphericity") == j.at("flow_steps").back().at("sphericity"));
  const auto& leaves = j.at("leaves");
  REQUIRE(leaves.size() == f.leaves.size());
  int crossing = 0;
  for (std::size_t k = 0; k < leaves.size(); ++k) {
    CHECK(leaves[k].at("genus") == j.at("metrics").at("genus_sequence")[k]);
    CHECK(fs::is_regular_file(dir / leaves[k].at("file").get<std::string>()));
    const nlohmann::json& s = leaves[k].at("simplification");
    CHECK(s.at("faces_after") == leaves[k].at("faces"));
    CHECK(s.at("faces_before").get<int>() > 400);
    if (s.at("mode") == "decimated") {  // to the budget, or above it where a neighbour is near
      CHECK(s.at("faces_after").get<int>() >= 399);
      CHECK(s.at("faces_after").get<int>() < s.at("faces_before").get<int>());
    }
    if (k == 0) continue;
    CHECK(leaves[k].at("volume").get<double>() < leaves[k - 1].at("volume").get<double>());
    crossing += !leaves[k].at("nesting").at("nested").get<bool>();
  }
  CHECK(crossing == j.at("metrics").at("nesting_violations"));
  CHECK(j.at("options").at("fem").size() == f.backend_options.size());
  CHECK(j.at("options").at("leaf_faces") == 400);
}
