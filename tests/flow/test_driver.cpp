// The shared driver against an analytic backend: a surface whose shape is known in closed form as a function
// of the injected volume, so the driver's injection-rate control, stopping tests and error handling can be
// checked exactly, independently of either real backend.
#include <catch2/catch.hpp>
#include <array>
#include <cmath>
#include <limits>

#include "foliate/core/errors.hpp"
#include "foliate/flow/driver.hpp"
#include "foliate/leaves/leaf.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "analytic_backend.hpp"
#include "test_support.hpp"

using namespace foliate;
using foliate::test::AnalyticBackend;
using foliate::test::CountingInterrupter;

namespace {

/// Options under which Section 3.1's rule alone sets Q: the step control's volume bound never binds.
FlowOptions paper_rule_only() {
  FlowOptions o;
  o.max_step_volume = 0.99;
  return o;
}

}  // namespace

TEST_CASE("a sphere about the source moves its closest point by alpha * rho per step", "[flow]") {
  AnalyticBackend backend(Vec3::Zero());
  FlowOptions o = paper_rule_only();
  o.sphericity_tolerance = 1e-30;  // a sphere never needs to stop: run to the cap
  o.max_steps = 8;
  Interrupter none;
  const FlowResult r = run_flow(backend, make_sphere(2.0, 3), o, none);
  REQUIRE(r.stop_reason == StopReason::MaxSteps);
  REQUIRE_FALSE(r.converged);
  REQUIRE(r.steps.size() == 9);
  for (std::size_t k = 1; k < r.steps.size(); ++k) {
    // Round-off: the analytic backend moves rho by exactly 1 + alpha; time and injected volume are sums of dtau.
    REQUIRE(r.steps[k].rho == Approx((1 + o.alpha) * r.steps[k - 1].rho).epsilon(1e-9));
    REQUIRE(r.steps[k].injected_volume - r.steps[k - 1].injected_volume ==
            Approx(std::abs(r.steps[k].injection_rate) * o.dtau));
    REQUIRE(r.steps[k].time == Approx(k * o.dtau));
  }
}

TEST_CASE("the driver stops when the sphericity tolerance is reached", "[flow]") {
  AnalyticBackend backend(Vec3(0.3, -0.1, -0.2));
  FlowOptions o = paper_rule_only();
  Interrupter none;
  int calls = 0;
  const FlowResult r = run_flow(backend, make_sphere(1.0, 3), o, none, [&](const FlowStep&) { ++calls; });
  REQUIRE(r.converged);
  REQUIRE(r.stop_reason == StopReason::Sphericity);
  REQUIRE(calls == int(r.steps.size()));
  REQUIRE(r.steps.back().sphericity <= o.sphericity_tolerance);
  REQUIRE(r.steps[r.steps.size() - 2].sphericity > o.sphericity_tolerance);
  // The gain control keeps the achieved move of the closest point near the requested one.
  for (std::size_t k = 2; k < r.steps.size(); ++k) {
    const double achieved = r.steps[k].rho / r.steps[k - 1].rho - 1;
    // 0.25 of alpha: this test's own bound on the gain control (driver.cpp); no documented figure.
    REQUIRE(achieved == Approx(o.alpha).epsilon(0.25));
  }
  REQUIRE(r.stats.counts.at("advance") == r.steps.size() - 1);
}

TEST_CASE("interruptions and solver errors keep the steps computed so far", "[flow]") {
  FlowOptions o = paper_rule_only();
  {
    AnalyticBackend backend(Vec3(0.3, 0, 0), 4);
    Interrupter none;
    const FlowResult r = run_flow(backend, make_sphere(1.0, 2), o, none);
    REQUIRE(r.stop_reason == StopReason::SolverError);
    REQUIRE(r.steps.size() == 4);
    REQUIRE(r.error.find("planned failure") != std::string::npos);
  }
  {
    AnalyticBackend backend(Vec3(0.3, 0, 0));
    CountingInterrupter stop_soon(6);
    const FlowResult r = run_flow(backend, make_sphere(1.0, 2), o, stop_soon);
    REQUIRE(r.stop_reason == StopReason::Interrupted);
    REQUIRE_FALSE(r.converged);
    REQUIRE(r.steps.size() >= 2);
  }
  {
    AnalyticBackend backend(Vec3::Zero());
    FlowOptions bad;
    bad.alpha = 0;
    Interrupter none;
    REQUIRE_THROWS_AS(run_flow(backend, make_sphere(1.0, 2), bad, none), UsageError);
  }
}

TEST_CASE("the step control bounds the volume one step removes, and leaves land near their even spacing",
          "[flow]") {
  // A sphere of radius r about the source is one of radius 1 / r in original coordinates: Section 3.1's step
  // (r to 1.1 r) removes 1 - 1.1^-3 = 25 % of the volume, five times the default bound of 5 %.
  // A slight ellipsoid, so that the front is never round to the tolerance (an icosphere's deviation can be 0).
  AnalyticBackend backend(Vec3(0.05, 0, 0));
  FlowOptions o;
  o.sphericity_tolerance = 1e-6;
  o.max_steps = 30;
  Interrupter none;
  const FlowResult r = run_flow(backend, make_sphere(2.0, 3), o, none);
  REQUIRE(r.stop_reason == StopReason::MaxSteps);
  const double v0 = r.steps.front().original_volume;
  // The first try is sized for a ball about the source, which this nearly is: no try is taken back.
  REQUIRE(r.stats.counts.at("rejected_steps") == 0);
  for (std::size_t k = 1; k < r.steps.size(); ++k) {
    const double removed = (r.steps[k - 1].original_volume - r.steps[k].original_volume) / v0;
    REQUIRE(removed > 0);
    REQUIRE(removed <= o.max_step_volume);
    // The first 12 steps are capped (the rule's own step removes more): each lands near 0.8 of the bound,
    // by the linear model refitted every step; 0.6 and 1 bracket the sphere's third-order departure.
    if (k <= 12) REQUIRE(removed >= 0.6 * o.max_step_volume);
  }
  REQUIRE(r.steps.back().original_volume < 0.4 * v0);
  const std::vector<int> chosen = select_leaf_steps(r.steps, 6);
  REQUIRE(chosen.size() == 6);
  const double vn = r.steps.back().original_volume;
  for (std::size_t k = 0; k < chosen.size(); ++k) {
    const double target = v0 + (vn - v0) * double(k) / 5;
    REQUIRE(std::abs(r.steps[chosen[k]].original_volume - target) / v0 <= o.max_step_volume / 2 + 1e-12);
  }
}

TEST_CASE("a folded try is taken back and redone with a quarter of the injection", "[flow]") {
  FlowOptions o = paper_rule_only();
  o.sphericity_tolerance = 1e-30;
  o.max_steps = 3;
  Interrupter none;
  const double rule_step = sphere_injection_rate(1.0, o.alpha, o.dtau) * o.dtau;  // step 1's |Q| dt
  {
    AnalyticBackend folds_once(Vec3::Zero(), -1, 0.5 * rule_step);
    const FlowResult r = run_flow(folds_once, make_sphere(1.0, 3), o, none);
    REQUIRE(r.stop_reason == StopReason::MaxSteps);
    REQUIRE(r.steps[1].rejected == 1);
    REQUIRE(std::abs(r.steps[1].injection_rate) * o.dtau == Approx(0.25 * rule_step).epsilon(0.05));
  }
  {
    AnalyticBackend always_folds(Vec3::Zero(), -1, 0.0);
    const FlowResult r = run_flow(always_folds, make_sphere(1.0, 3), o, none);
    REQUIRE(r.stop_reason == StopReason::SolverError);
    REQUIRE(r.error.find("folded") != std::string::npos);
    REQUIRE(r.steps.size() == 1);
    REQUIRE(r.stats.counts.at("advance") == 7);  // the first try and six retries
  }
}

TEST_CASE("the sphere injection rate follows the radius law", "[flow]") {
  const double rho = 1.7, alpha = 0.2, dtau = 0.1;
  const double q = sphere_injection_rate(rho, alpha, dtau);
  const double r1 = std::cbrt(rho * rho * rho + 3 * q * dtau / (4 * M_PI));
  // Round-off: the analytic step is exact.
  REQUIRE(r1 == Approx((1 + alpha) * rho).epsilon(1e-12));
}

namespace {

// A front that ends round about the source but took a detour, grew by the wrong volume, or is not a sphere:
// the cases where "round" alone would call a run converged.
class EndsRoundBackend : public FlowBackend {
 public:
  enum class Fault { Detour, Overgrowth, Torus };
  explicit EndsRoundBackend(Fault fault) : fault_(fault) {}
  std::string name() const override { return "ends-round"; }
  void initialize(const SurfaceMesh& boundary, Interrupter&) override {
    boundary_ = boundary;
    r_ = std::cbrt(3 * enclosed_volume(boundary) / (4 * M_PI));
  }
  void advance(double q, double dtau, Interrupter&) override {
    ++steps_;
    const double growth = fault_ == Fault::Overgrowth ? 2.0 : 1.0;  // twice the volume injected
    r_ = std::cbrt(r_ * r_ * r_ + growth * 3 * std::abs(q) * dtau / (4 * M_PI));
  }
  void save() override { saved_ = {r_, double(steps_)}; }
  void restore() override {
    r_ = saved_[0];
    steps_ = int(saved_[1]);
  }
  SurfaceMesh free_surface() const override {
    if (steps_ == 0) return boundary_;
    if (fault_ == Fault::Torus) return make_torus(r_, 0.01 * r_, 64, 8);
    // The detour: step 1 is the sphere moved by a fifth of its radius.
    const Vec3 c = fault_ == Fault::Detour && steps_ == 1 ? Vec3(0.2 * r_, 0, 0) : Vec3::Zero();
    return make_sphere(r_, 3, c);
  }
  const Stats& stats() const override { return stats_; }
  std::map<std::string, double> option_values() const override { return {}; }

 private:
  Fault fault_;
  SurfaceMesh boundary_;
  double r_ = 1;
  int steps_ = 0;
  std::array<double, 2> saved_{1, 0};
  Stats stats_;
};

}  // namespace

TEST_CASE("a round last front is not converged when the flow broke its invariants", "[flow]") {
  Interrupter never;
  const SurfaceMesh start = make_ellipsoid(Vec3(3, 1, 1), 3);  // far from round: no stop at step 0
  FlowOptions o = paper_rule_only();  // these fronts jump by their own rules, whatever the injection
  o.max_steps = 5;
  o.sphericity_tolerance = 0.05;  // the icosphere's own deviation is about 0.02
  {
    EndsRoundBackend b(EndsRoundBackend::Fault::Detour);
    const FlowResult r = run_flow(b, start, o, never);
    // Drift of a shift by d is d / vol^(1/3) (tests/metrics): 0.2 / (4 pi / 3)^(1/3) = 0.12 > 0.02.
    CHECK_FALSE(r.converged);
    CHECK(r.stop_reason == StopReason::MomentDrift);
    REQUIRE(r.warnings.size() == 1);
    CHECK(r.warnings[0].find("first-moment drift") != std::string::npos);
  }
  {
    EndsRoundBackend b(EndsRoundBackend::Fault::Overgrowth);
    const FlowResult r = run_flow(b, start, o, never);
    CHECK_FALSE(r.converged);
    CHECK(r.stop_reason == StopReason::VolumeLaw);
    FlowOptions loose = o;
    loose.max_volume_error = 2.0;  // the error of about 1 (plus the meshes' own volume deficits) is within it
    EndsRoundBackend again(EndsRoundBackend::Fault::Overgrowth);
    CHECK(run_flow(again, start, loose, never).converged);
  }
  {
    FlowOptions any_shape = o;
    any_shape.sphericity_tolerance = 0.5;  // a thin torus about the source is "round" to this
    EndsRoundBackend b(EndsRoundBackend::Fault::Torus);
    const FlowResult r = run_flow(b, start, any_shape, never);
    CHECK_FALSE(r.converged);
    CHECK(r.stop_reason == StopReason::Genus);
  }
}

TEST_CASE("a first step that removes more than a ball would is taken back and redone to 0.8 of the bound",
          "[flow]") {
  // The overgrowth backend's domain grows by twice the volume injected, so the ball's prediction removes
  // about twice 0.8 of the bound; the retry scales Q by the measured removal.
  // It starts from a slight ellipsoid (a sphere would count as converged at step 0).
  EndsRoundBackend b(EndsRoundBackend::Fault::Overgrowth);
  FlowOptions o;
  o.max_steps = 1;
  Interrupter none;
  const FlowResult r = run_flow(b, make_ellipsoid(Vec3(1.05, 1, 1), 3), o, none);
  REQUIRE(r.steps.size() == 2);
  REQUIRE(r.steps[1].rejected == 1);
  const double removed = 1 - r.steps[1].original_volume / r.steps[0].original_volume;
  CHECK(removed <= o.max_step_volume);
  CHECK(removed >= 0.6 * o.max_step_volume);
}

TEST_CASE("a removal that does not follow the injection is kept after one retry, with a warning", "[flow]") {
  // The detour backend's step 1 jumps from an ellipsoid to a sphere whatever Q is.
  EndsRoundBackend b(EndsRoundBackend::Fault::Detour);
  FlowOptions o;
  o.max_steps = 1;
  Interrupter none;
  const FlowResult r = run_flow(b, make_ellipsoid(Vec3(3, 1, 1), 3), o, none);
  REQUIRE(r.steps.size() == 2);
  REQUIRE(r.steps[1].rejected == 1);
  REQUIRE(r.warnings.size() == 1);
  CHECK(r.warnings[0].find("did not shrink with the injection") != std::string::npos);
}
