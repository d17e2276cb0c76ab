#include <catch2/catch.hpp>
#include <cmath>

#include "foliate/fem/fem_backend.hpp"
#include "foliate/flow/driver.hpp"
#include "foliate/inversion/inversion.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/metrics/shape.hpp"

using namespace foliate;

TEST_CASE("a centred sphere stays a centred sphere and follows R^3 = R0^3 + 3|Q|t/(4 pi)", "[fem]") {
  // A sphere of radius 0.5 about the injection point inverts to a sphere of radius 2 about the source.
  const SurfaceMesh inverted = invert_mesh(make_sphere(0.5, 3));
  FemOptions fo;
  auto backend = make_fem_backend(fo);
  FlowOptions flow;
  flow.max_steps = 20;
  flow.sphericity_tolerance = 1e-300;  // it is a sphere from the start: run the full 20 steps
  Interrupter none;
  const FlowResult result = run_flow(*backend, inverted, flow, none);
  REQUIRE(result.error.empty());
  REQUIRE(result.steps.size() == 21);
  const double r0 = radial_extent(result.steps.front().surface, Vec3::Zero()).mean;
  for (const FlowStep& s : result.steps) {
    const RadialExtent r = radial_extent(s.surface, Vec3::Zero());
    const double expected = std::cbrt(r0 * r0 * r0 + 3.0 * s.injected_volume / (4.0 * M_PI));
    INFO("step " << s.step << " radius " << r.mean << " expected " << expected << " sphericity " << r.deviation());
    CHECK(std::pow(r.mean / expected, 3) == Approx(1.0).epsilon(0.01));
    CHECK(r.deviation() < 0.01);
  }
  // It grew substantially, so the check above is not vacuous.
  CHECK(radial_extent(result.steps.back().surface, Vec3::Zero()).mean > 2.0 * r0);
  CHECK(result.stats.counts.at("outward_violations") == 0);
}
