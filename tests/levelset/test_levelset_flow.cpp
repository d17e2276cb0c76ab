// The level-set backend driven by foliate::run_flow on shapes built here, checked against the exact flow's
// invariants (method notes, section 3): the sphere law, volume growth equal to the injected volume, constant
// first and traceless quadratic moments, nested leaves, falling genus, final sphericity.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "foliate/core/errors.hpp"
#include "foliate/flow/driver.hpp"
#include "foliate/inversion/inversion.hpp"
#include "foliate/levelset/levelset_backend.hpp"
#include "foliate/input/injection.hpp"
#include "foliate/input/io.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/metrics/distance.hpp"
#include "foliate/metrics/moments.hpp"
#include "foliate/metrics/nesting.hpp"
#include "foliate/metrics/shape.hpp"
#include "test_support.hpp"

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

// The leaves as the pipeline writes them, in original coordinates, outermost first: the input itself,
// then the fronts of steps 1, 2, ... (step 0's front is the grid's copy of the input, not a leaf).
std::vector<SurfaceMesh> leaves(const SurfaceMesh& input, const FlowResult& r, const Frame& frame = {}) {
  std::vector<SurfaceMesh> out{input};
  for (std::size_t k = 1; k < r.steps.size(); ++k) out.push_back(from_inverted(r.steps[k].surface, frame));
  return out;
}

}  // namespace

void check_sphere_run(const LevelSetOptions& lo, int steps, double tolerance) {
  FlowOptions fo;
  fo.max_step_volume = 0.99;       // Section 3.1's rule alone: alpha sets each step's growth
  fo.sphericity_tolerance = 1e-9;  // a sphere is already round: run a fixed number of steps
  fo.max_steps = steps;
  const FlowResult r = run(make_sphere(0.8, 4), lo, fo);
  REQUIRE(r.stop_reason == StopReason::MaxSteps);
  REQUIRE(int(r.steps.size()) == steps + 1);
  INFO("sphere law error " << sphere_law_error(r));
  CHECK(sphere_law_error(r) < tolerance);
  // The volume grew by about (1 + alpha)^(3 * steps).
  CHECK(r.steps.back().inverted_volume > std::pow(1.25, steps) * r.steps.front().inverted_volume);
  for (const FlowStep& s : r.steps) {
    // The driver's default sphericity tolerance (FlowOptions, 0.01).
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

// The tests of the inverted grid run it from the start (original_resolution = 0); the flow ends on it.
LevelSetOptions inverted_grid(int resolution) {
  LevelSetOptions lo;
  lo.original_resolution = 0;
  lo.resolution = resolution;
  return lo;
}

TEST_CASE("levelset: a sphere about the source follows R^3 = R0^3 + 3 V / (4 pi), coarse", "[levelset]") {
  LevelSetOptions lo = inverted_grid(40);
  // Spec: docs/levelset.md Tests, the sphere law within 4 % over 4 steps at resolution 40 (measured 1.0 % at
  // 2473d2f; sphericity at most 0.0023 against the driver's 0.01).
  check_sphere_run(lo, 4, 0.04);
}

TEST_CASE("levelset: a sphere about the source follows R^3 = R0^3 + 3 V / (4 pi) within 1 %", "[levelset][slow]") {
  // Spec: docs/levelset.md Tests, the sphere law within 1 % over 6 steps at 96.
  check_sphere_run(inverted_grid(96), 6, 0.01);
}

TEST_CASE("levelset: the sphere-law error shrinks when the resolution doubles", "[levelset]") {
  FlowOptions fo;
  fo.sphericity_tolerance = 1e-9;
  fo.max_steps = 3;
  fo.alpha = 0.05;  // small steps, so the time error stays below the space error
  double previous = 0;
  for (int resolution : {24, 48}) {
    const LevelSetOptions lo = inverted_grid(resolution);
    const double err = sphere_law_error(run(make_sphere(0.8, 4), lo, fo));
    INFO("resolution " << resolution << " error " << err);
    if (previous > 0) CHECK(err < previous);
    previous = err;
  }
}

TEST_CASE("levelset: a grid-scale bump decays when the driver step moves the front several voxels", "[levelset]") {
  // A degree-12 zonal bump (wavelength about 8 voxels at resolution 40) decays like R^-14 relative to the
  // radius: by 97 % in one step of alpha = 0.3. The driver step moves the front about 5 voxels; done as one
  // explicit update it would amplify the bump (measured: sphericity stuck at 3 to 4 %), so the backend
  // splits it into sub-steps of at most max_front_move voxels.
  const LevelSetOptions lo = inverted_grid(40);
  FlowOptions fo;
  fo.alpha = 0.3;
  fo.max_step_volume = 0.99;  // Section 3.1's rule alone, so that each step moves the front about 5 voxels
  fo.sphericity_tolerance = 1e-9;
  fo.max_steps = 3;
  const FlowResult r = run(make_harmonic_sphere(0.7, 12, 0.03, 5), lo, fo);
  REQUIRE(r.stop_reason == StopReason::MaxSteps);
  CHECK(r.stats.counts.at("front_substeps") >= 3 * 4);
  for (std::size_t k = 1; k < r.steps.size(); ++k) {
    INFO("step " << k << " sphericity " << r.steps[k].sphericity);
    // Spec: docs/levelset.md Tests, below 1 % sphericity at 5 voxels per step (measured at most 0.0023, 2473d2f).
    CHECK(r.steps[k].sphericity < 0.01);
  }
}

void check_invariants(const SurfaceMesh& shape, const LevelSetOptions& lo, double volume_tol, double moment_tol) {
  // Section 3.1's rule alone: at resolution 32 the step control's twice as many steps add up the grid's
  // per-step drift, and the off-centre sphere ends over the 0.02 bound (b9a23e7; docs/levelset.md).
  FlowOptions fo;
  fo.max_step_volume = 0.99;
  const FlowResult r = run(shape, lo, fo);
  INFO("steps " << r.steps.size() << " stop " << to_string(r.stop_reason) << " " << r.error);
  REQUIRE(r.converged);
  // Converged: at most the driver's sphericity tolerance (FlowOptions, 0.01).
  CHECK(r.steps.back().sphericity <= 0.01);
  CHECK(sphere_law_error(r) < volume_tol);
  const VolumeMoments m0 = volume_moments(r.steps.front().surface);
  double first = 0, quadratic = 0;
  for (const FlowStep& s : r.steps) {
    const VolumeMoments m = volume_moments(s.surface);
    first = std::max(first, first_moment_drift(m0, m));
    quadratic = std::max(quadratic, quadratic_moment_drift(m0, m));
  }
  INFO("volume error " << sphere_law_error(r) << " first drift " << first << " quadratic drift " << quadratic);
  CHECK(first < moment_tol);
  CHECK(quadratic < moment_tol);
  CHECK(nesting_violations(leaves(shape, r)) == 0);
  for (const FlowStep& s : r.steps) CHECK(genus(s.surface) == 0);
}

TEST_CASE("levelset: leaf 1 lies inside the input although the grid's first front does not", "[levelset]") {
  // A bumpy sphere far off the source at a coarse grid: the grid's copy of the input misses some of it,
  // and on the far side the first step barely moves the front. The input containment after step 1 must
  // still put the first leaf strictly inside the input; without it the leaf crosses the input.
  SurfaceMesh shape = make_harmonic_sphere(0.55, 5, 0.12, 4);  // radius 0.48 to 0.62
  for (Vec3& v : shape.vertices) v.x() += 0.3;                 // within the unit ball, source inside
  FlowOptions fo;
  fo.max_steps = 1;
  LevelSetOptions lo = inverted_grid(32);
  const FlowResult with = run(shape, lo, fo);
  REQUIRE(with.steps.size() == 2);
  CHECK(with.stats.counts.at("input_samples_outside") > 0);  // the grid's first front did not contain it
  CHECK(with.stats.counts.at("input_samples_lost") == 0);
  CHECK(check_nesting(shape, from_inverted(with.steps[1].surface, Frame{})).nested());
  lo.input_containment = 0;
  const FlowResult without = run(shape, lo, fo);
  REQUIRE(without.steps.size() == 2);
  CHECK_FALSE(check_nesting(shape, from_inverted(without.steps[1].surface, Frame{})).nested());
}

TEST_CASE("levelset: an off-centre sphere keeps its volume law and moments, converges round", "[levelset]") {
  // Resolution 32 keeps this fast. Spec: the driver's bounds, volume law 0.02 and moment drift 0.02 (FlowOptions,
  // docs/cli.md), as for the bumpy sphere below; measured at 2473d2f: volume law 1.7 %, first-moment drift
  // 0.0023, quadratic 0.00014 (was 0.07 and 0.05, after a 5.5 % measured on older code).
  check_invariants(make_sphere(0.5, 4, Vec3(0.15, 0, 0)), inverted_grid(32), 0.02, 0.02);
}

TEST_CASE("levelset: a bumpy sphere keeps its volume law and moments, converges round", "[levelset][slow]") {
  // Spec: docs/levelset.md Tests, volume law 2 %, moment drift 0.02.
  check_invariants(make_harmonic_sphere(0.7, 3, 0.15, 4), inverted_grid(64), 0.02, 0.02);
}

TEST_CASE("levelset: a solid torus around the source loses its handle and converges", "[levelset][slow]") {
  // Tube about the z axis through the origin: centre (-R, 0, 0), so the origin is on the tube's core circle.
  const double major = 0.4, minor = 0.18;  // reaches 0.98 from the origin: inside the unit ball
  const SurfaceMesh torus = make_torus(major, minor, 64, 32, Vec3(-major, 0, 0));
  const LevelSetOptions lo = inverted_grid(64);
  const FlowResult r = run(torus, lo, FlowOptions{});
  INFO("steps " << r.steps.size() << " stop " << to_string(r.stop_reason) << " " << r.error);
  REQUIRE(r.converged);
  CHECK(genus(r.steps.front().surface) == 1);
  CHECK(genus(r.steps.back().surface) == 0);
  for (std::size_t k = 1; k < r.steps.size(); ++k) CHECK(genus(r.steps[k].surface) <= genus(r.steps[k - 1].surface));
  CHECK(nesting_violations(leaves(torus, r)) == 0);
}

TEST_CASE("levelset: real meshes of genus 1 to 3 converge to genus 0 with nested leaves", "[levelset][slow]") {
  for (const char* name : {"knot1.off", "eight.off", "elephant.off"}) {
    const SurfaceMesh mesh = read_mesh(test::real_mesh(name));
    const Frame frame = make_frame(mesh, default_injection_point(mesh));
    auto backend = make_levelset_backend(LevelSetOptions{});
    Interrupter none;
    const FlowResult r = run_flow(*backend, to_inverted(mesh, frame), FlowOptions{}, none);
    INFO(name << ": steps " << r.steps.size() << " stop " << to_string(r.stop_reason) << " " << r.error);
    CHECK(r.converged);
    // The original-coordinates grid keeps every handle in the first front; the flow closes them later.
    CHECK(genus(r.steps.front().surface) == genus(mesh));
    CHECK(genus(r.steps.back().surface) == 0);
    for (std::size_t k = 1; k < r.steps.size(); ++k) CHECK(genus(r.steps[k].surface) <= genus(r.steps[k - 1].surface));
    CHECK(nesting_violations(leaves(mesh, r, frame)) == 0);
  }
}

TEST_CASE("levelset: options out of range are usage errors", "[levelset]") {
  LevelSetOptions lo;
  lo.resolution = 4;
  CHECK_THROWS_AS(make_levelset_backend(lo), UsageError);
  lo = LevelSetOptions{};
  lo.time_order = 3;
  CHECK_THROWS_AS(make_levelset_backend(lo), UsageError);
  lo = LevelSetOptions{};
  lo.max_front_move = 0;
  CHECK_THROWS_AS(make_levelset_backend(lo), UsageError);
  lo = LevelSetOptions{};
  lo.potential_coarsening = 4;
  CHECK_THROWS_AS(make_levelset_backend(lo), UsageError);
  lo.potential_coarsening = 3;
  lo.band_half_width = 3;
  CHECK_NOTHROW(make_levelset_backend(lo));
  lo.band_half_width = 4;
  lo.potential_coarsening = 0;
  CHECK_THROWS_AS(make_levelset_backend(lo), UsageError);
}

TEST_CASE("levelset: an interrupted run stops with Interrupted", "[levelset]") {
  auto backend = make_levelset_backend(LevelSetOptions{});
  FlagInterrupter stop;
  stop.request();
  CHECK_THROWS_AS(run_flow(*backend, to_inverted(make_sphere(0.8, 3), Frame{}), FlowOptions{}, stop), Interrupted);
}

namespace {

// A body of radius 0.3 about the source with one thin limb along +x out to 0.9: a cone of half-angle 0.05
// (0.09 across at its tip), blended into the body up to 0.09. Star-shaped, so genus 0.
SurfaceMesh make_limb_shape(int subdivisions) {
  SurfaceMesh m = make_sphere(1.0, subdivisions);
  for (Vec3& v : m.vertices) {
    const double angle = std::acos(std::clamp(v.x(), -1.0, 1.0));
    const double t = std::clamp((0.09 - angle) / 0.04, 0.0, 1.0);
    v *= 0.3 + 0.6 * t * t * (3 - 2 * t);
  }
  return m;
}

double max_x(const SurfaceMesh& m) {
  double x = -1e9;
  for (const Vec3& v : m.vertices) x = std::max(x, v.x());
  return x;
}

}  // namespace

TEST_CASE("levelset, original coordinates: a sphere about the source follows the sphere law", "[levelset]") {
  // u = r / |x| outside a centred sphere is the monopole for which the far-field Robin faces are exact.
  LevelSetOptions lo;
  lo.original_resolution = 40;
  lo.potential_coarsening = 1;  // the potential on the front's lattice (the coarser one: a test below)
  lo.resolution = 16;  // the coarsest inverted grid: the flow stays on the original one for these steps
  FlowOptions fo;
  fo.sphericity_tolerance = 1e-9;
  fo.max_steps = 3;
  const FlowResult r = run(make_sphere(0.8, 4), lo, fo);
  REQUIRE(r.stop_reason == StopReason::MaxSteps);
  CHECK(r.stats.counts.at("switch_step") == 0);
  INFO("sphere law error " << sphere_law_error(r));
  // Spec: docs/levelset.md Tests, 1 % over 3 steps at 40 voxels across.
  CHECK(sphere_law_error(r) < 0.01);
  for (const FlowStep& s : r.steps) CHECK(s.sphericity < 0.01);
}

TEST_CASE("levelset, original coordinates: an off-centre sphere keeps its volume law and moments", "[levelset]") {
  // The source 0.15 off the centre: the leaf's charge is not at the source, so the far field needs the
  // charges' correction f, and an error in it shows in the first moments (method notes, sections 3, 8).
  LevelSetOptions lo;
  lo.original_resolution = 48;
  lo.resolution = 32;
  // Spec: docs/levelset.md Tests, volume law 2 % (the flow ends on an inverted grid of 32) and first-moment
  // drift 0.005.
  check_invariants(make_sphere(0.5, 4, Vec3(0.15, 0, 0)), lo, 0.02, 0.005);
}

TEST_CASE("levelset, original coordinates: a thin limb far from the source is in the first front and leaf 1",
          "[levelset]") {
  const SurfaceMesh shape = make_limb_shape(6);
  const double diagonal = bounding_box(shape).diagonal();
  LevelSetOptions lo;
  lo.original_resolution = 64;
  FlowOptions fo;
  fo.max_steps = 1;
  // The driver sizes Q for the closest point as if the domain were a ball (paper, Section 3.1), and the
  // limb's tip is that point but retracts far faster (|x|^5 and a thin tip's large gradient): at the
  // default alpha one step takes 65 % of the limb. A small alpha shows that the flow, not the grid, takes it.
  fo.alpha = 0.005;
  const FlowResult r = run(shape, lo, fo);
  REQUIRE(r.steps.size() == 2);
  const SurfaceMesh first = from_inverted(r.steps[0].surface, Frame{});
  const double error = surface_distance(first, shape).hausdorff / diagonal;
  const FlowResult old = run(shape, inverted_grid(96), fo);
  const double old_error = surface_distance(from_inverted(old.steps[0].surface, Frame{}), shape).hausdorff / diagonal;
  const SurfaceMesh leaf1 = from_inverted(r.steps[1].surface, Frame{});
  INFO("first front: Hausdorff " << error << " of the diagonal (inverted grid at 96: " << old_error
                                 << "), reaches x = " << max_x(first) << "; leaf 1 reaches x = " << max_x(leaf1)
                                 << "; input samples lost " << r.stats.counts.at("input_samples_lost") << ", excess "
                                 << r.stats.counts.at("input_largest_excess") << " voxels");
  const NestingCheck nest = check_nesting(shape, leaf1);
  INFO("outside samples " << nest.outside_samples << " depth " << nest.outside_depth << " intersect " << nest.surfaces_intersect);
  // Spec: docs/levelset.md Tests, at 64 voxels across the first front is within 0.01 of the diagonal (the
  // limb's rim is a right-angled edge), under half the inverted grid's error at 96.
  CHECK(error < 0.01);
  CHECK(error < 0.5 * old_error);
  CHECK(max_x(first) > 0.9 - 0.01);
  CHECK(max_x(leaf1) > 0.3 + 0.75 * 0.6);
  CHECK(check_nesting(shape, leaf1).nested());
}

TEST_CASE("levelset, original coordinates: a thin handle survives step 0 and closes later", "[levelset][slow]") {
  // A solid torus whose tube (0.16 across) passes through the source: its far side, 0.8 away, is what a
  // uniform inverted grid loses first. The source 0.08 from the surface also makes every move near it large
  // in the inverted domain (lengths scale by 1 / |x|^2), which is what the volume law checks.
  const double major = 0.4, minor = 0.08;
  const SurfaceMesh torus = make_torus(major, minor, 128, 32, Vec3(-major, 0, 0));
  LevelSetOptions lo;
  lo.original_resolution = 96;
  const FlowResult r = run(torus, lo, FlowOptions{});
  INFO("steps " << r.steps.size() << " stop " << to_string(r.stop_reason) << " " << r.error);
  REQUIRE(r.converged);
  std::vector<int> g;
  for (const FlowStep& s : r.steps) g.push_back(genus(s.surface));
  // The handle is in the first front and closes in the flow (during step 1 at the default alpha: the far
  // side is the thinnest and fastest part, docs/levelset.md Known limitations).
  CHECK(g.at(0) == 1);
  CHECK(g.back() == 0);
  for (std::size_t k = 1; k < g.size(); ++k) CHECK(g[k] <= g[k - 1]);
  CHECK(nesting_violations(leaves(torus, r)) == 0);
}

namespace {

// A body of radius 0.3 about the source with a thin flat fin: the slab |y| < thickness / 2, x < 0.85,
// |z| < 0.3 (star-shaped about the source, so genus 0), as the radial function of a fine sphere.
SurfaceMesh make_fin_shape(double thickness, int subdivisions) {
  SurfaceMesh m = make_sphere(1.0, subdivisions);
  for (Vec3& v : m.vertices) {
    double r = 0.3;
    if (v.x() > 0) {
      const double fin = std::min({thickness / 2 / std::max(std::abs(v.y()), 1e-9), 0.85 / v.x(),
                                   0.3 / std::max(std::abs(v.z()), 1e-9)});
      r = std::max(r, fin);
    }
    v *= r;
  }
  return m;
}

}  // namespace

TEST_CASE("levelset, original coordinates: a thin fin keeps genus 0 as it retracts", "[levelset]") {
  // The fin is 1.1 voxels thick at 64 across, one lattice plane in places, which the grid's first front
  // bulges past. Pulling leaf 1 inside the input there turns points of that plane wet, which opens holes
  // (genus 0 to 5 at step 1) unless keep_genus holds them: leaf 1 then crosses the input there, by the
  // grid's own error, and the fin retracts from its rim in the later steps.
  const SurfaceMesh shape = make_fin_shape(0.02, 6);
  const BoundingBox box = bounding_box(shape);
  const double h = (box.max - box.min).maxCoeff() / 64;
  int opened = 0;
  for (bool keep : {true, false}) {
    LevelSetOptions lo;
    lo.original_resolution = 64;
    lo.keep_genus = keep;
    FlowOptions fo;
    fo.max_steps = 5;
    const FlowResult r = run(shape, lo, fo);
    REQUIRE(r.steps.size() == 6);
    std::vector<int> g;
    for (const FlowStep& s : r.steps) g.push_back(genus(s.surface));
    INFO("keep_genus " << keep << ": genus " << g[0] << " " << g[1] << " " << g[2] << " " << g[3] << " " << g[4]
                       << " " << g[5]);
    if (!keep) {
      opened = *std::max_element(g.begin(), g.end());
      continue;
    }
    for (const FlowStep& s : r.steps) {
      CHECK(genus(s.surface) == 0);
      CHECK(connected_components(s.surface) == 1);
    }
    CHECK(r.stats.counts.at("genus_held_voxels") > 0);
    // The fin retracts from its rim, out at 0.85.
    CHECK(max_x(from_inverted(r.steps.back().surface, Frame{})) < 0.6);
    const std::vector<SurfaceMesh> fronts = leaves(shape, r);
    const NestingCheck first = check_nesting(shape, fronts[1]);
    INFO("leaf 1 outside the input at " << first.outside_samples << " samples, by up to " << first.outside_depth / h
                                        << " voxels");
    CHECK(first.outside_depth < 0.5 * h);
    // The pieces the genus test kept outside are counted, where leaf 1 crosses the input.
    CHECK((r.stats.counts.at("input_samples_lost") > 0) == !first.nested());
    CHECK(nesting_violations(std::vector<SurfaceMesh>(fronts.begin() + 1, fronts.end())) == 0);
  }
  // Without the test the fin opens: the shape checks what it is meant to.
  CHECK(opened > 0);
}

namespace {

// A body of radius 0.3 about the source with two parallel fingers from the origin out to x = 0.8, `gap`
// apart: rounded by `r` about a segment (half_height 0: capsules) or about a rectangle reaching half_height
// in z (plates, whose facing walls are flat). Where the gap is narrower than the grid resolves, its first
// front webs them.
SurfaceMesh make_fork_shape(double gap, double h, double r, double half_height) {
  const double y = r + gap / 2;
  const auto finger = [&](const Vec3& p, double yc) {
    const Vec3 a(std::clamp(p.x(), 0.0, 0.8), yc, std::clamp(p.z(), -half_height, half_height));
    return (p - a).norm() - r;
  };
  const auto f = [&](const Vec3& p) { return std::min({p.norm() - 0.3, finger(p, y), finger(p, -y)}); };
  return make_implicit_surface(f, Vec3(-0.4, -0.4, -0.4), Vec3(1.0, 0.4, 0.4), h);
}

// One step of the original grid at 64 across with the input containment's reach `reach`, and leaf 1 against
// the input.
struct FirstStep {
  FlowResult flow;
  SurfaceMesh leaf1;
  NestingCheck nest;
  double outside = 0;  ///< input pieces outside the first front
  double lost = 0;     ///< of those, still outside after the input containment
  double excess = 0;   ///< the largest excess, voxels
};

FirstStep first_step(const SurfaceMesh& shape, double reach) {
  LevelSetOptions lo;
  lo.original_resolution = 64;
  lo.input_containment = reach;
  FlowOptions fo;
  fo.max_steps = 1;
  FirstStep s;
  s.flow = run(shape, lo, fo);
  REQUIRE(s.flow.steps.size() == 2);
  s.leaf1 = from_inverted(s.flow.steps[1].surface, Frame{});
  s.nest = check_nesting(shape, s.leaf1);
  s.outside = s.flow.stats.counts.at("input_samples_outside");
  s.lost = s.flow.stats.counts.at("input_samples_lost");
  s.excess = s.flow.stats.counts.at("input_largest_excess");
  return s;
}

std::string describe(const FirstStep& s, double reach, double h) {
  std::ostringstream o;
  o << "reach " << reach << " voxels: input pieces outside the first front " << s.outside << ", up to "
    << s.excess << " voxels; still outside " << s.lost << "; leaf 1 outside the input at "
    << s.nest.outside_samples << " samples, by up to " << s.nest.outside_depth / h << " voxels";
  return o.str();
}

}  // namespace

TEST_CASE("levelset, original coordinates: fingers the grid webs are pulled apart by the first step",
          "[levelset]") {
  // Two fingers 0.6 voxels apart at 64 across: no lattice point lies in most of the gap, so the grid's first
  // front fills it and the input's facing walls lie inside that front, by up to 1.5 voxels. The input
  // containment of step 1 opens the gap (a groove from the outside in, which keeps the topology), so at the
  // default reach leaf 1 nests in the input; with a reach of a quarter voxel it crosses the input.
  const double e = 1.16, h = e / 64;
  const SurfaceMesh shape = make_fork_shape(0.6 * h, 0.01, 0.06, 0.0);
  REQUIRE(genus(shape) == 0);
  const double standard = LevelSetOptions{}.input_containment;
  for (double reach : {standard, 0.25}) {
    const FirstStep s = first_step(shape, reach);
    INFO(describe(s, reach, h));
    CHECK(genus(s.flow.steps[1].surface) == 0);
    CHECK(connected_components(s.flow.steps[1].surface) == 1);
    CHECK(s.excess > 1.0);
    // The report's count of pieces left outside says whether leaf 1 crosses the input, as an independent
    // test of the two surfaces does.
    CHECK((s.lost > 0) == !s.nest.nested());
    if (reach == standard) CHECK(s.nest.nested());
  }
}

TEST_CASE("levelset, original coordinates: a web reaching past the input containment is left, and counted",
          "[levelset]") {
  // Plates 0.06 thick and 0.22 tall in z, 0.6 voxels apart: their facing walls are flat over 0.16 in z, so
  // the web between them reaches more than input_containment voxels into the first front (to the narrow
  // band's 3). Step 1 leaves it whole, containing only the pieces within a voxel, as a reach of 1 does; leaf
  // 1 crosses the input there. Containing every piece within the reach instead would carve the web's rim
  // (docs/levelset.md, Decisions).
  const double e = 1.16, h = e / 64;
  const SurfaceMesh shape = make_fork_shape(0.6 * h, 0.01, 0.03, 0.08);
  REQUIRE(genus(shape) == 0);
  const double standard = LevelSetOptions{}.input_containment;
  REQUIRE(standard > 1);
  std::vector<FirstStep> at;
  for (double reach : {standard, 1.0}) {
    const FirstStep& s = at.emplace_back(first_step(shape, reach));
    INFO(describe(s, reach, h));
    REQUIRE(s.excess > standard);
    CHECK(genus(s.flow.steps[1].surface) == 0);
    CHECK(connected_components(s.flow.steps[1].surface) == 1);
    CHECK(s.lost > 0);
    CHECK(s.lost < s.outside);  // the pieces within a voxel were contained
    CHECK(!s.nest.nested());
    // What leaf 1 holds outside the input is the web, in the gap: at most half its width from a wall.
    CHECK(s.nest.outside_depth < 0.3 * h * 1.05);
  }
  CHECK(at[0].lost == at[1].lost);
  CHECK(at[0].leaf1.vertices.size() == at[1].leaf1.vertices.size());
  CHECK(enclosed_volume(at[0].leaf1) == Approx(enclosed_volume(at[1].leaf1)).epsilon(1e-9));
}

TEST_CASE("levelset, original coordinates: the potential on a lattice half as fine as the front's",
          "[levelset]") {
  // The front keeps its own lattice; the potential is solved on every second lattice point (method notes,
  // section 8: it is smooth at the scale of the front's voxel), so its cost is that of the coarse lattice.
  SECTION("a sphere about the source follows the sphere law") {
    LevelSetOptions lo;
    lo.original_resolution = 80;
    lo.potential_coarsening = 2;
    lo.resolution = 16;
    FlowOptions fo;
    fo.sphericity_tolerance = 1e-9;
    fo.max_steps = 3;
    const FlowResult r = run(make_sphere(0.8, 4), lo, fo);
    REQUIRE(r.stop_reason == StopReason::MaxSteps);
    INFO("sphere law error " << sphere_law_error(r));
    // Spec: docs/levelset.md Tests, 1 % over 3 steps with the potential at 40 voxels across.
    CHECK(sphere_law_error(r) < 0.01);
  }
  SECTION("a fin the front's lattice resolves stays inside the input and keeps genus 0") {
    // The fin of the test above at twice the front's resolution, 2.2 voxels thick, with the potential's
    // lattice 64 across: the front's lattice there.
    const SurfaceMesh shape = make_fin_shape(0.02, 6);
    LevelSetOptions lo;
    lo.original_resolution = 128;
    lo.potential_coarsening = 2;
    FlowOptions fo;
    fo.max_steps = 3;
    const FlowResult r = run(shape, lo, fo);
    REQUIRE(r.steps.size() == 4);
    for (const FlowStep& s : r.steps) {
      CHECK(genus(s.surface) == 0);
      CHECK(connected_components(s.surface) == 1);
    }
    INFO("held " << r.stats.counts.at("genus_held_voxels") << ", input pieces lost "
                 << r.stats.counts.at("input_samples_lost"));
    const std::vector<SurfaceMesh> fronts = leaves(shape, r);
    CHECK(nesting_violations(fronts) == 0);
    CHECK(r.stats.counts.at("input_samples_lost") == 0);
  }
}
