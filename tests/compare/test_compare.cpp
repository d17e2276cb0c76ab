#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "foliate/compare/compare.hpp"
#include "foliate/core/errors.hpp"
#include "foliate/input/io.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "test_support.hpp"

using namespace foliate;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json read_json(const fs::path& p) {
  std::ifstream in(p);
  REQUIRE(in);
  return json::parse(in);
}

/// Few leaves and a loose stopping test: the comparison's own logic is under test, not the backends' accuracy.
CompareOptions quick_options() {
  CompareOptions o;
  o.foliation.leaves = 4;
  o.foliation.flow.sphericity_tolerance = 0.05;
  o.foliation.flow.alpha = 0.2;
  o.foliation.flow.max_steps = 60;
  o.foliation.levelset.resolution = 48;
  o.foliation.levelset.original_resolution = 48;
  o.distance.samples = 4000;
  return o;
}

/// A smooth non-spherical solid (degree-3 harmonic bump): the flow has to move it towards a sphere.
SurfaceMesh bumpy_sphere() { return make_harmonic_sphere(0.5, 3, 0.25, 3); }

/// Counts the entries of `dir` whose name starts with `prefix` (staging folders left behind).
int entries_starting_with(const fs::path& dir, const std::string& prefix) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string().rfind(prefix, 0) == 0;
  return n;
}

}  // namespace

TEST_CASE("compare runs both backends from the same frame and matches leaves by volume fraction",
          "[compare][slow]") {
  const fs::path scratch = test::scratch_dir("compare_bumpy");
  const fs::path dir = scratch / "out";
  const CompareOptions options = quick_options();
  RunOutputOptions out;
  Interrupter none;
  const Comparison c = compare_backends(bumpy_sphere(), "bumpy sphere", dir, options, out, none);

  // The folder is complete and nothing is left beside it.
  for (const char* f : {"compare.json", "compare.md", "fem/report.json", "levelset/report.json"}) {
    INFO(f);
    REQUIRE(fs::is_regular_file(dir / f));
  }
  REQUIRE(entries_starting_with(scratch, ".out") == 0);

  // Same injection point and frame in both run reports, equal to the comparison's.
  const json fem = read_json(dir / "fem/report.json");
  const json ls = read_json(dir / "levelset/report.json");
  REQUIRE(fem["backend"] == "fem");
  REQUIRE(ls["backend"] == "levelset");
  REQUIRE(fem["injection_point"] == ls["injection_point"]);
  REQUIRE(fem["frame"] == ls["frame"]);
  REQUIRE(fem["frame"]["scale"].get<double>() == c.frame.scale);

  // One match per FEM leaf after the input itself; each uses the nearest level-set state by volume fraction.
  REQUIRE(c.matches.size() + 1 == c.fem.result.leaves.size());
  REQUIRE(c.matches.size() >= 2);
  const std::vector<double>& g = c.levelset.step_volume_fraction;
  // Round-off: step 0's volume over the input's own volume.
  REQUIRE(g.front() == Approx(1.0).epsilon(1e-12));
  for (const LeafMatch& m : c.matches) {
    const double gap = std::abs(m.levelset_volume_fraction - m.fem_volume_fraction);
    for (double gs : g) REQUIRE(std::abs(gs - m.fem_volume_fraction) >= gap);
    REQUIRE(m.fem_volume_fraction < 1.0);
    // Both backends approximate the same flow on a smooth shape: matched leaves agree to a few percent of
    // the size of the input.
    // 0.1 of the diagonal: this test's own bound; no documented or measured figure (docs promise none).
    REQUIRE(m.hausdorff < 0.1);
    REQUIRE(m.mean <= m.hausdorff);
  }

  // The reported distance is the metric on the written files, relative to the bounding-box diagonal.
  const double diag = bounding_box(bumpy_sphere()).diagonal();
  REQUIRE(c.bbox_diagonal == Approx(diag));
  bool checked = false;
  for (const LeafMatch& m : c.matches) {
    if (m.levelset_leaf < 0) continue;
    const SurfaceMesh a = read_mesh(dir / "fem" / leaf_file_name(m.fem_leaf, "ply"));
    const SurfaceMesh b = read_mesh(dir / "levelset" / leaf_file_name(m.levelset_leaf, "ply"));
    const SurfaceDistance d = surface_distance(a, b, options.distance);
    // Round-off: the same distance computed on the files written (shortest round-trip decimals).
    REQUIRE(d.hausdorff / diag == Approx(m.hausdorff).epsilon(1e-9));
    REQUIRE(d.mean / diag == Approx(m.mean).epsilon(1e-9));
    checked = true;
  }
  REQUIRE(checked);

  // compare.json carries every per-backend figure and the matches.
  const json cj = read_json(dir / "compare.json");
  for (const char* b : {"fem", "levelset"}) {
    const json& r = cj["backends"][b];
    for (const char* key : {"converged", "stop_reason", "steps", "total_s", "stages", "peak_rss_mb",
                            "final_sphericity", "nesting_violations", "moment_drift", "volume_growth_error",
                            "genus_sequence"}) {
      INFO(b << " " << key);
      REQUIRE(r.contains(key));
    }
    REQUIRE(r["peak_rss_mb"].get<double>() > 0);
    REQUIRE(r["genus_sequence"].size() == (b == std::string("fem") ? fem : ls)["leaves"].size());
  }
  REQUIRE(cj["matches"].size() == c.matches.size());
}

TEST_CASE("compare refuses a non-empty output folder before running and leaves nothing when interrupted",
          "[compare]") {
  const fs::path scratch = test::scratch_dir("compare_refuse");
  const fs::path dir = scratch / "out";
  fs::create_directories(dir);
  std::ofstream(dir / "keep.txt") << "x";
  RunOutputOptions out;
  Interrupter none;
  REQUIRE_THROWS_AS(compare_backends(bumpy_sphere(), "s", dir, quick_options(), out, none), OutputError);
  REQUIRE(fs::is_regular_file(dir / "keep.txt"));

  FlagInterrupter stop;
  stop.request();
  const fs::path dir2 = scratch / "interrupted";
  REQUIRE_THROWS_AS(compare_backends(bumpy_sphere(), "s", dir2, quick_options(), out, stop), Interrupted);
  REQUIRE(!fs::exists(dir2));
  REQUIRE(entries_starting_with(scratch, ".interrupted") == 0);
}
