// foliate_mesh: the stage that ties validation, inversion, the flow and leaf extraction together.
#include <catch2/catch.hpp>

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
