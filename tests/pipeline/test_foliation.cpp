// foliate_mesh: the stage that ties validation, inversion, the flow and leaf extraction together.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cstring>
#include <map>
#include <memory>
#include <string>

#include "foliate/core/memory_bound.hpp"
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

namespace {

// A level-set run on coarse grids from a point off the centre of a sphere, taking `max_steps` steps (the
// sphere is never round enough to stop earlier).
FoliationOptions coarse_levelset_run(int max_steps, int leaves) {
  FoliationOptions o;
  o.backend = "levelset";
  o.injection_point = Vec3(0.1, 0.05, 0.0);
  o.levelset.resolution = 24;
  o.levelset.original_resolution = 24;
  o.flow.max_steps = max_steps;
  o.flow.sphericity_tolerance = 1e-9;
  o.leaves = leaves;
  return o;
}

}  // namespace

TEST_CASE("the memory bound stops the flow mid-run: the steps so far are the leaves, and the containment is skipped",
          "[pipeline][memory][resources]") {
  // The step callback takes 192 MiB more at step 2, over a bound 96 MiB above the run's own needs: the next
  // polls see the watcher's flag, within step 3.
  FoliationOptions o = coarse_levelset_run(50, 0);
  o.max_memory_mb = current_rss_mb() + 96;
  std::unique_ptr<char[]> ballast;
  const std::size_t bytes = std::size_t(192) << 20;
  const StepCallback grow = [&](const FlowStep& s) {
    if (s.step != 2) return;
    ballast.reset(new char[bytes]);
    std::memset(ballast.get(), 1, bytes);
  };
  FlagInterrupter none;
  const Foliation f = foliate_mesh(make_sphere(0.5, 3), o, none, grow);
  REQUIRE(ballast);
  REQUIRE(f.flow.stop_reason == StopReason::MaxMemory);
  REQUIRE(f.stop.reason == StopReason::MaxMemory);
  REQUIRE(f.stop.stage == "flow");
  REQUIRE(f.stop.error.find("memory bound of " + std::to_string(int(o.max_memory_mb)) + " MiB") != std::string::npos);
  REQUIRE(f.flow.error == f.stop.error);
  REQUIRE(f.flow.steps.size() >= 3);  // steps 0 to 2 at least, kept
  REQUIRE(f.flow.steps.size() <= 4);  // stopped within step 3
  REQUIRE(f.leaves.size() == f.flow.steps.size());
  REQUIRE(f.containment.empty());
  REQUIRE(f.stop.skipped == std::vector<std::string>{"leaf_containment", "metrics"});
  REQUIRE(!f.metrics.nesting_measured);  // the geometric checks wait for a run that is not stopped
  REQUIRE(!f.metrics.surface_error_measured);  // measured after the flow, which the bound stopped
  REQUIRE(std::any_of(f.warnings.begin(), f.warnings.end(), [](const std::string& w) {
    return w.find("not contained: consecutive leaves may cross (the memory bound stopped the run during the flow)") != std::string::npos;
  }));
}

TEST_CASE("an interrupt after the flow keeps the flow's leaves, neither contained nor simplified", "[pipeline][interrupt]") {
  // Raised by the last step's callback: the driver ends at its step cap before it polls again, so the flow is
  // whole and the first poll after it, in the first front's distance to the input (the metrics), sees it.
  FoliationOptions o = coarse_levelset_run(3, 3);
  o.simplify.target_faces = 100;
  FlagInterrupter flag;
  const Foliation f = foliate_mesh(make_sphere(0.5, 3), o, flag, [&](const FlowStep& s) {
    if (s.step == 3) flag.request();
  });
  REQUIRE(f.flow.stop_reason == StopReason::MaxSteps);
  REQUIRE(f.stop.reason == StopReason::Interrupted);
  REQUIRE(f.stop.stage == "metrics");
  REQUIRE(f.stop.skipped == std::vector<std::string>{"leaf_containment", "leaf_simplification", "metrics"});
  REQUIRE(!f.metrics.surface_error_measured);
  REQUIRE(f.leaves.size() == 3);
  REQUIRE(f.containment.empty());
  REQUIRE(f.simplification.empty());
  for (std::size_t k = 1; k < f.leaves.size(); ++k) {
    // As the flow gave them: the extraction of their steps, every face kept.
    const Leaf raw = extract_leaf(f.flow.steps[std::size_t(f.leaves[k].step)], f.frame);
    REQUIRE(f.leaves[k].mesh.faces.size() == raw.mesh.faces.size());
    REQUIRE(f.leaves[k].mesh.faces.size() > 100);
  }
  int warnings = 0;
  for (const std::string& w : f.warnings) {
    warnings += w.find("(the run was interrupted during the metrics)") != std::string::npos;
  }
  REQUIRE(warnings == 3);
}

TEST_CASE("step_leaves gives every flow step's leaf, the written leaves at their steps", "[pipeline]") {
  FoliationOptions o = coarse_levelset_run(6, 3);
  Interrupter none;
  const Foliation f = foliate_mesh(make_sphere(0.5, 3), o, none);
  REQUIRE(f.flow.steps.size() == 7);
  REQUIRE(f.leaves.size() == 3);
  std::vector<int> written;
  const std::vector<SurfaceMesh> steps = step_leaves(f, written);
  REQUIRE(steps.size() == f.flow.steps.size());
  REQUIRE(written.size() == f.leaves.size());
  for (std::size_t i = 0; i < written.size(); ++i) {
    REQUIRE(f.flow.steps[written[i]].step == f.leaves[i].step);
    // The written leaf as the post-processing left it (leaf 0 is the input itself, not the first front).
    REQUIRE(steps[written[i]].vertices == f.leaves[i].mesh.vertices);
  }
  // A step between written leaves is its front inverted back, as a leaf of that step would be.
  const int between = written[0] + 1;
  REQUIRE(between < written[1]);
  REQUIRE(steps[between].vertices == extract_leaf(f.flow.steps[between], f.frame).mesh.vertices);
}
