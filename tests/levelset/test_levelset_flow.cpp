// The level-set backend driven by foliate::run_flow on shapes built here, checked against the exact flow's
// invariants (method notes, section 3): the sphere law, volume growth equal to the injected volume, constant
// first and traceless quadratic moments, nested leaves, falling genus, final sphericity.
#include <catch2/catch.hpp>

#include <cmath>

#include "foliate/core/errors.hpp"
#include "foliate/flow/driver.hpp"
#include "foliate/inversion/inversion.hpp"
#include "foliate/levelset/levelset_backend.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/metrics/moments.hpp"
#include "foliate/metrics/nesting.hpp"
#include "foliate/metrics/shape.hpp"

using namespace foliate;

namespace {

FlowResult run(const SurfaceMesh& normalized, const LevelSetOptions& lo, const FlowOptions& fo) {
  const SurfaceMesh inverted = to_inverted(normalized, Frame{});
  auto backend = make_levelset_backend(lo);
  Interrupter none;
  return run_flow(*backend, inverted, fo, none);
}

// Largest relative error of the sphere law R^3 = R0^3 + 3 V_injected / (4 pi) over the steps, with R the
// volume-equivalent radius of each free surface.
double sphere_law_error(const FlowResult& r) {
  const double r0 = r.steps.front().inverted_volume;
  double worst = 0;
  for (const FlowStep& s : r.steps) {
    const double predicted = r0 + s.injected_volume;
    worst = std::max(worst, std::abs(s.inverted_volume - predicted) / predicted);
  }
  return worst;
}

// Leaves in original (here: normalized) coordinates, outermost first.
std::vector<SurfaceMesh> leaves(const FlowResult& r) {
  std::vector<SurfaceMesh> out;
  for (const FlowStep& s : r.steps) out.push_back(from_inverted(s.surface, Frame{}));
  return out;
}

}  // namespace

TEST_CASE("levelset: a sphere about the source follows R^3 = R0^3 + 3 V / (4 pi)", "[levelset]") {
  FlowOptions fo;
  fo.sphericity_tolerance = 1e-9;  // a sphere is already round: run a fixed number of steps
  fo.max_steps = 6;
  const FlowResult r = run(make_sphere(0.8, 4), LevelSetOptions{}, fo);
  REQUIRE(r.stop_reason == "max_steps");
  REQUIRE(r.steps.size() == 7);
  CHECK(sphere_law_error(r) < 0.01);
  // The volume grew by a factor of about (1 + alpha)^(3 * steps).
  CHECK(r.steps.back().inverted_volume > 4 * r.steps.front().inverted_volume);
  for (const FlowStep& s : r.steps) {
    CHECK(s.sphericity < 0.01);
    CHECK(genus(s.surface) == 0);
    CHECK(connected_components(s.surface) == 1);
  }
  CHECK(r.stats.counts.at("nonmanifold_edges") == 0);
  CHECK(r.stats.counts.at("resamples") >= 1);  // the domain outgrew the resolution and was coarsened
  for (const char* stage : {"grid_build", "potential_solve", "speed_extension", "advection", "renormalization",
                            "resampling", "extraction"}) {
    CHECK(r.stats.seconds.count(stage) == 1);
  }
}

TEST_CASE("levelset: the sphere-law error shrinks when the resolution doubles", "[levelset]") {
  FlowOptions fo;
  fo.sphericity_tolerance = 1e-9;
  fo.max_steps = 3;
  fo.alpha = 0.05;  // small steps, so the time error stays below the space error
  double previous = 0;
  for (int resolution : {24, 48}) {
    LevelSetOptions lo;
    lo.resolution = resolution;
    const double err = sphere_law_error(run(make_sphere(0.8, 4), lo, fo));
    INFO("resolution " << resolution << " error " << err);
    if (previous > 0) CHECK(err < previous);
    previous = err;
  }
}

TEST_CASE("levelset: an off-centre sphere keeps its moments and converges to a round leaf", "[levelset]") {
  LevelSetOptions lo;
  lo.resolution = 64;
  const FlowResult r = run(make_sphere(0.5, 4, Vec3(0.15, 0, 0)), lo, FlowOptions{});
  REQUIRE(r.converged);
  CHECK(r.steps.back().sphericity <= 0.01);
  CHECK(sphere_law_error(r) < 0.03);
  const VolumeMoments m0 = volume_moments(r.steps.front().surface);
  for (const FlowStep& s : r.steps) {
    const VolumeMoments m = volume_moments(s.surface);
    CHECK(first_moment_drift(m0, m) < 0.02);
    CHECK(quadratic_moment_drift(m0, m) < 0.02);
  }
  CHECK(nesting_violations(leaves(r)) == 0);
}

TEST_CASE("levelset: options out of range are usage errors", "[levelset]") {
  LevelSetOptions lo;
  lo.resolution = 4;
  CHECK_THROWS_AS(make_levelset_backend(lo), UsageError);
  lo = LevelSetOptions{};
  lo.time_order = 3;
  CHECK_THROWS_AS(make_levelset_backend(lo), UsageError);
}

TEST_CASE("levelset: an interrupted run stops with Interrupted", "[levelset]") {
  auto backend = make_levelset_backend(LevelSetOptions{});
  FlagInterrupter stop;
  stop.request();
  CHECK_THROWS_AS(run_flow(*backend, to_inverted(make_sphere(0.8, 3), Frame{}), FlowOptions{}, stop), Interrupted);
}
