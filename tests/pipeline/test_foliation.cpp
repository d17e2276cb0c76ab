// foliate_mesh: the stage that ties validation, inversion, the flow and leaf extraction together.
#include <catch2/catch.hpp>
#include <algorithm>
#include <map>
#include <string>

#include "foliate/core/progress.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/pipeline/foliation.hpp"

using namespace foliate;

TEST_CASE("leaf 0 is the input and carries the input's own genus and volume", "[pipeline]") {
  // A thin solid torus on a coarse inverted grid alone: the first free surface loses the handle (the tube is
  // about two voxels wide), so measures taken from it would report genus 0 for the input.
  const double major = 1.0, minor = 0.12;
  const SurfaceMesh torus = make_torus(major, minor, 48, 16);
  FoliationOptions o;
  o.backend = "levelset";
  o.injection_point = Vec3(major, 0, 0);
  o.levelset.resolution = 16;
  o.levelset.original_resolution = 0;
  o.flow.max_steps = 1;
  o.flow.max_step_volume = 0.99;  // the grid's step-1 jump does not follow Q: the step control would warn too
  o.leaves = 0;
  FlagInterrupter none;
  const Foliation f = foliate_mesh(torus, o, none);
  REQUIRE(f.leaves.size() == 2);
  REQUIRE(genus(f.flow.steps.front().surface) == 0);  // the premise: the grid lost the handle
  REQUIRE(f.leaves[0].mesh.faces == torus.faces);
  REQUIRE(f.leaves[0].genus == 1);
  // Round-off: leaf 0 is the input itself.
  REQUIRE(f.leaves[0].volume == Approx(enclosed_volume(torus)).epsilon(1e-12));
  REQUIRE(f.metrics.genus_sequence.front() == 1);
  // Both losses are reported: the handle, and how far the first surface departs from the input.
  REQUIRE(f.warnings.size() == 2);
  // Spec: docs/report.md, the run warns above 0.01.
  REQUIRE(f.metrics.initial_surface_error > 0.01);
  int genus_warnings = 0;
  for (const std::string& w : f.warnings) genus_warnings += w.find("genus 0 but the input has genus 1") != std::string::npos;
  REQUIRE(genus_warnings == 1);
}

TEST_CASE("a dumbbell with the source in one bulb: the far bulb drains through its neck in both backends",
          "[pipeline]") {
  // Two balls of radius 0.4 at z = -0.5 and 0.5, a neck of radius 0.1, the source in the lower ball. The far ball
  // does not pinch off: in both backends every front stays one genus-0 piece and retreats down the neck (the
  // documented outcome, docs/fem.md "Tests"), and the two backends agree on how far.
  const SurfaceMesh dumbbell = make_dumbbell(0.4, 0.5, 0.1, 64, 24);
  FlagInterrupter none;
  std::map<std::string, std::vector<double>> top;  // z of each leaf's highest point, per backend
  for (const std::string backend : {"fem", "levelset"}) {
    FoliationOptions o;
    o.backend = backend;
    o.injection_point = Vec3(0, 0, -0.5);
    o.levelset.original_resolution = 48;
    o.levelset.resolution = 48;
    const Foliation f = foliate_mesh(dumbbell, o, none);
    INFO(backend << ": " << to_string(f.flow.stop_reason) << " " << f.flow.error);
    REQUIRE(f.flow.converged);
    for (const FlowStep& s : f.flow.steps) {
      CHECK(edge_connected_components(s.surface) == 1);
      CHECK(genus(s.surface) == 0);
    }
    REQUIRE(f.leaves.size() == 10);
    for (const Leaf& l : f.leaves) top[backend].push_back(bounding_box(l.mesh).max.z());
    // Leaf 5 holds about half the volume: the far ball's centre is gone, the neck above the near ball
    // (whose top is at z = -0.1) is not.
    CHECK(top[backend][5] < 0.5);
    CHECK(top[backend][5] > -0.1);
  }
  // The first leaf without the far ball's centre (z = 0.5). Where the retreating tip sits in the neck depends
  // on the discretization (0.21 to 0.39 at leaf 5 between these two, 2026-12-18), the leaf that loses the
  // ball less so: measured the same leaf at both backends' defaults and here.
  auto first_drained = [](const std::vector<double>& z) {
    return int(std::find_if(z.begin(), z.end(), [](double t) { return t < 0.5; }) - z.begin());
  };
  INFO("fem drains at leaf " << first_drained(top["fem"]) << ", levelset at " << first_drained(top["levelset"]));
  CHECK(std::abs(first_drained(top["fem"]) - first_drained(top["levelset"])) <= 1);
}
