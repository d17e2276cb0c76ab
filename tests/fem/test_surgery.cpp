// Section 2.9: the t1/t2 decision rule, the degenerate-face criteria and the removal with hole filling.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "foliate/core/errors.hpp"
#include "foliate/fem/surgery.hpp"
#include "foliate/inversion/inversion.hpp"
#include "foliate/input/io.hpp"
#include "foliate/mesh/detail/self_intersections.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/pipeline/foliation.hpp"
#include "test_support.hpp"

using namespace foliate;

namespace {

std::vector<bool> feed(SurgeryRule& rule, const std::vector<int>& counts) {
  std::vector<bool> out;
  for (int d : counts) out.push_back(rule.remove(d));
  return out;
}

/// Faces of `mesh` whose centroid satisfies `keep`.
template <class Pred>
std::vector<int> faces_where(const SurfaceMesh& mesh, Pred keep) {
  std::vector<int> out;
  for (std::size_t i = 0; i < mesh.faces.size(); ++i) {
    const Face& f = mesh.faces[i];
    const Vec3 c = (mesh.vertices[f[0]] + mesh.vertices[f[1]] + mesh.vertices[f[2]]) / 3.0;
    if (keep(c)) out.push_back(int(i));
  }
  return out;
}

}  // namespace

TEST_CASE("the t1/t2 rule waits while the count grows below t2 and removes once it stalls", "[fem][surgery]") {
  SurgeryRule rule(5, 100);
  // Grow, then stall above t1: removal at the first repeat.
  CHECK(feed(rule, {3, 8, 20, 40, 40}) == std::vector<bool>{false, false, false, false, true});
  rule.reset();
  // A jump above t2 removes at once, growing or not.
  CHECK(feed(rule, {2, 150}) == std::vector<bool>{false, true});
  CHECK(feed(rule, {120, 101}) == std::vector<bool>{true, true});
  rule.reset();
  // At or below t1 nothing is removed, even when the count stalls.
  CHECK(feed(rule, {5, 5, 5, 0, 0, 4, 4}) == std::vector<bool>(7, false));
  rule.reset();
  // A count that falls is a wait (the paper's rule does not fire), a repeat after it fires.
  CHECK(feed(rule, {50, 30, 30}) == std::vector<bool>{false, false, true});
  rule.reset();
  // The first count has no predecessor to repeat; exactly t2 after an increase is a wait.
  CHECK(feed(rule, {40, 100, 100}) == std::vector<bool>{false, false, true});
  CHECK_THROWS_AS(SurgeryRule(10, 10), UsageError);
  CHECK_THROWS_AS(SurgeryRule(-1, 10), UsageError);
}

TEST_CASE("removing a band around a torus's tube and filling lowers the genus; a patch is refused", "[fem][surgery]") {
  const SurfaceMesh torus = make_torus(1.0, 0.3, 48, 16);
  REQUIRE(genus(torus) == 1);
  // A band across the tube (|angle about z| small): removing it leaves a cylinder with two openings.
  const std::vector<int> band = faces_where(torus, [](const Vec3& c) { return std::abs(std::atan2(c.y(), c.x())) < 0.1; });
  REQUIRE(!band.empty());
  const SurgeryResult cut = remove_and_fill(torus, band);
  CHECK(cut.applied);
  CHECK(cut.genus_before == 1);
  CHECK(cut.genus_after == 0);
  CHECK(cut.holes == 2);
  CHECK(cut.faces_removed >= int(band.size()));
  CHECK(cut.faces_cut_off == 0);
  CHECK(genus(cut.surface) == 0);
  CHECK(connected_components(cut.surface) == 1);
  // Closed and still outward: the enclosed volume is positive, a little below the torus's (a slice is gone).
  const double v0 = enclosed_volume(torus), v1 = enclosed_volume(cut.surface);
  // Analytic: the band |phi| < 0.1 holds 0.2 / (2 pi) = 3.2 % of the volume, so about 0.97 v0 is left; 0.9 is
  // slack (measured 0.976, 2473d2f).
  CHECK(v1 > 0.9 * v0);
  CHECK(v1 < v0);

  // A patch on the outer equator: one opening, the genus would stay 1, so nothing is applied.
  const std::vector<int> patch =
      faces_where(torus, [](const Vec3& c) { return (c - Vec3(1.3, 0.0, 0.0)).norm() < 0.15; });
  REQUIRE(!patch.empty());
  const SurgeryResult refused = remove_and_fill(torus, patch);
  CHECK_FALSE(refused.applied);
  CHECK(refused.genus_after == 1);
  CHECK(refused.holes == 1);
  CHECK(refused.surface.empty());

  // Two bands cut the tube twice: the shorter arc between them (a quarter of the tube) is cut off with them
  // and counted, which the contact surgery refuses (docs/fem.md, High genus).
  const std::vector<int> bands = faces_where(torus, [](const Vec3& c) {
    const double phi = std::atan2(c.y(), c.x());
    return std::abs(phi) < 0.1 || std::abs(phi - M_PI / 2) < 0.1;
  });
  const SurgeryResult twice = remove_and_fill(torus, bands);
  CHECK(twice.applied);
  CHECK(twice.genus_after == 0);
  CHECK(twice.holes == 2);
  // Analytic: the arc 0.1 < phi < pi/2 - 0.1 holds (pi/2 - 0.2) / (2 pi) = 21.8 % of the faces (equal-angle
  // grid).
  const double arc = double(twice.faces_cut_off) / double(torus.faces.size());
  INFO("cut off " << twice.faces_cut_off << " of " << torus.faces.size() << " faces");
  CHECK(arc > 0.18);
  CHECK(arc < 0.25);
}

TEST_CASE("the SDF criterion finds thin solids and not thick ones, and falls back on invalid input", "[fem][surgery]") {
  // find_degenerate_faces takes the free surface in inverted coordinates and measures the leaf, its inversion.
  SurgeryOptions o;
  o.criterion = SurgeryCriterion::Sdf;
  o.mu = 1e-2;
  const SurfaceMesh thick = make_torus(0.6, 0.2, 48, 16, Vec3(0.0, 0.0, 0.1));
  const SurfaceMesh thin = make_torus(0.6, 0.004, 48, 16, Vec3(0.0, 0.0, 0.1));  // tube diameter 0.5% of the size
  const DegenerateFaces none = find_degenerate_faces(invert_mesh(thick), o);
  CHECK(none.warning.empty());
  CHECK(none.criterion == SurgeryCriterion::Sdf);
  CHECK(none.faces.empty());
  const DegenerateFaces all = find_degenerate_faces(invert_mesh(thin), o);
  CHECK(all.warning.empty());
  CHECK(all.criterion == SurgeryCriterion::Sdf);
  // 0.9: this test's own bound (every face of a solid thinner than mu is degenerate up to the SDF's ray noise);
  // measured: all 1536 (2473d2f).
  CHECK(all.faces.size() > 0.9 * thin.faces.size());
  // The SDF polls an interrupter between blocks of faces (refined_elephant.off's 89k faces took 80 s).
  FlagInterrupter flag;
  CHECK(find_degenerate_faces(invert_mesh(thin), o, &flag).faces == all.faces);
  flag.request();
  CHECK_THROWS_AS(find_degenerate_faces(invert_mesh(thin), o, &flag), Interrupted);

  // A zero-area face (a vertex moved onto a neighbour) breaks the SDF's normals: area criterion, with a warning.
  SurfaceMesh broken = thick;
  const Face f = broken.faces[0];
  broken.vertices[f[1]] = broken.vertices[f[0]];
  const DegenerateFaces fallback = find_degenerate_faces(invert_mesh(broken), o);
  CHECK(fallback.criterion == SurgeryCriterion::Area);
  CHECK_THAT(fallback.warning, Catch::Contains("zero-area"));
  CHECK(!fallback.faces.empty());  // the collapsed faces are degenerate by area

  // The guard's threshold (docs/fem.md): a face below 1e-14 of the squared diagonal is "zero-area". A sliver is
  // made by splitting face 0 at a point close to its first edge, sized to 1e-13 and 1e-15 of it.
  const double diag2 = std::pow(bounding_box(thick).diagonal(), 2);
  const auto with_sliver = [&](double relative_area) {
    SurfaceMesh m = thick;
    const Face g = m.faces[0];
    const Vec3 a = m.vertices[g[0]], b = m.vertices[g[1]], c = m.vertices[g[2]];
    const double height = 2.0 * relative_area * diag2 / (b - a).norm();
    const Vec3 towards = (c - 0.5 * (a + b)).normalized();
    const double sine = towards.cross((b - a).normalized()).norm();
    const int p = int(m.vertices.size());
    m.vertices.push_back(0.5 * (a + b) + (height / sine) * towards);
    m.faces[0] = {g[0], g[1], p};
    m.faces.push_back({g[1], g[2], p});
    m.faces.push_back({g[2], g[0], p});
    REQUIRE(0.5 * (b - a).cross(m.vertices[p] - a).norm() / diag2 == Approx(relative_area).epsilon(1e-3));
    return find_degenerate_faces(invert_mesh(m), o);
  };
  const DegenerateFaces above = with_sliver(1e-13);
  CHECK(above.criterion == SurgeryCriterion::Sdf);
  CHECK(above.warning.empty());
  const DegenerateFaces below = with_sliver(1e-15);
  CHECK(below.criterion == SurgeryCriterion::Area);
  CHECK_THAT(below.warning, Catch::Contains("zero-area"));
}

TEST_CASE("the area criterion finds faces far below the leaf's mean, relative to its total area", "[fem][surgery]") {
  SurgeryOptions o;
  o.criterion = SurgeryCriterion::Area;
  o.theta = 1e-6;
  const SurfaceMesh sphere = make_sphere(0.5, 3, Vec3(0.05, 0.0, 0.0));  // 1280 faces, each ~ 8e-4 of the area
  CHECK(find_degenerate_faces(invert_mesh(sphere), o).faces.empty());
  // Pull one vertex almost onto a neighbour: the faces on that short edge become slivers.
  SurfaceMesh pinched = sphere;
  const Face f = pinched.faces[0];
  pinched.vertices[f[1]] = pinched.vertices[f[0]] + 1e-5 * (pinched.vertices[f[1]] - pinched.vertices[f[0]]);
  const DegenerateFaces d = find_degenerate_faces(invert_mesh(pinched), o);
  CHECK(d.criterion == SurgeryCriterion::Area);
  CHECK(d.faces.size() >= 2);  // the two faces on the collapsed edge
  CHECK(d.faces.size() <= 12);  // and nothing far from it
  CHECK(std::find(d.faces.begin(), d.faces.end(), 0) != d.faces.end());
}

namespace {

struct SurgeryRun {
  Foliation run;
  int input_genus = 0;
};

/// The whole pipeline with the FEM backend and surgery by `criterion` (`refine_input` as given: the default
/// unless a test says otherwise).
SurgeryRun run_with_surgery(const SurfaceMesh& input, SurgeryCriterion criterion, double theta = 1e-5,
                            double refine_input = FemOptions{}.refine_input) {
  FoliationOptions o;
  o.backend = "fem";
  o.fem.surgery.criterion = criterion;
  o.fem.surgery.theta = theta;
  o.fem.refine_input = refine_input;
  Interrupter none;
  SurgeryRun r;
  r.input_genus = genus(input);
  r.run = foliate_mesh(input, o, none);
  return r;
}

/// What every high-genus run must show (docs/fem.md, "High genus"): convergence to a genus-0 sphere-like final
/// leaf; a free-surface genus that falls only at the steps of recorded surgeries, each by the drop it records,
/// by `criterion` or by contact; written leaves of exactly their flow state's genus (the containment changes no
/// leaf's topology, so --no-contain-leaves gives the same sequence); Richardson's first moment within 0.02 and
/// the volume law within 2 %.
void check_surgeries(const SurgeryRun& r, SurgeryCriterion criterion, const char* name) {
  const Foliation& f = r.run;
  std::string events;
  for (const SurgeryEvent& e : f.flow.surgeries) {
    events += " [step " + std::to_string(e.step) + " " + e.criterion + " d=" + std::to_string(e.degenerate_faces) +
              " genus " + std::to_string(e.genus_before) + "->" + std::to_string(e.genus_after) + "]";
  }
  INFO(name << ": " << f.flow.steps.size() - 1 << " steps, stop: " << to_string(f.flow.stop_reason) << " " << f.flow.error
            << ", surgeries:" << events << ", nesting violations " << f.metrics.nesting_violations << " ("
            << f.metrics.nesting_violations_across_surgery << " across a surgery) "
            << (f.warnings.empty() ? std::string() : f.warnings.back()));
  REQUIRE(f.flow.converged);
  CHECK(f.metrics.final_sphericity <= FlowOptions{}.sphericity_tolerance);
  CHECK(genus(f.flow.steps.back().surface) == 0);
  CHECK(f.leaves.back().genus == 0);
  REQUIRE(!f.flow.surgeries.empty());
  int genus_now = r.input_genus;
  for (const SurgeryEvent& e : f.flow.surgeries) {
    CHECK(e.genus_before == genus_now);
    CHECK(e.genus_after <= e.genus_before - 1);
    CHECK((e.criterion == to_string(criterion) || e.criterion == "contact"));
    CHECK(e.faces_removed >= e.degenerate_faces);
    genus_now = e.genus_after;
  }
  CHECK(genus_now == 0);
  std::size_t next_event = 0;
  for (std::size_t s = 1; s < f.flow.steps.size(); ++s) {
    int expected = genus(f.flow.steps[s - 1].surface);
    for (; next_event < f.flow.surgeries.size() && f.flow.surgeries[next_event].step == int(s); ++next_event) {
      expected = f.flow.surgeries[next_event].genus_after;
    }
    INFO("step " << s);
    CHECK(genus(f.flow.steps[s].surface) == expected);
  }
  for (const Leaf& leaf : f.leaves) {
    INFO("leaf " << leaf.index << " (step " << leaf.step << ")");
    CHECK(leaf.genus == genus(f.flow.steps[leaf.step].surface));
  }
  // The goal is 0.01; measured 0.0007 to 0.016 (docs/fem.md, "High genus"), so the bound is the convergence
  // check's default.
  CHECK(f.metrics.moment_drift < FlowOptions{}.max_moment_drift);
  // Spec: docs/fem.md Tests, volume error < 2 % (and FlowOptions::max_volume_error 0.02); the fast torus: 0.08 %.
  CHECK(f.metrics.volume_growth_error < 0.02);
}

/// Leaves nest except across a surgery (Section 2.9 removes part of the unflooded solid there).
void check_nesting_except_surgery(const SurgeryRun& r) {
  CHECK(r.run.metrics.nesting_violations == r.run.metrics.nesting_violations_across_surgery);
}

/// A solid torus whose tube thins from radius 0.52 (at +x, where the injection point goes) to 0.08 opposite:
/// the thin side pinches off within the first steps.
SurfaceMesh pinching_torus() {
  const int nu = 64, nv = 16;
  SurfaceMesh m;
  for (int i = 0; i < nu; ++i) {
    const double u = 2 * M_PI * i / nu, r = 0.3 + 0.22 * std::cos(u);
    for (int j = 0; j < nv; ++j) {
      const double v = 2 * M_PI * j / nv;
      m.vertices.emplace_back((1 + r * std::cos(v)) * std::cos(u), (1 + r * std::cos(v)) * std::sin(u), r * std::sin(v));
    }
  }
  auto id = [&](int i, int j) { return (i % nu) * nv + j % nv; };
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return m;
}

SurfaceMesh test_torus() { return make_torus(1.0, 0.35, 48, 16); }

}  // namespace

TEST_CASE("a solid torus converges to a sphere through one surgery", "[fem][surgery]") {
  // 1536 faces: about 15 s. The handle is cut by contact, before the SDF's count stalls.
  const SurgeryRun r = run_with_surgery(test_torus(), SurgeryCriterion::Sdf);
  check_surgeries(r, SurgeryCriterion::Sdf, "torus");
  REQUIRE(r.run.flow.surgeries.size() == 1);
  CHECK(r.run.flow.surgeries[0].criterion == "contact");
  check_nesting_except_surgery(r);
}

TEST_CASE("a pinching handle is cut where the free surface would first pass through itself", "[fem][surgery]") {
  // About 7 s a run. Measured (2026-12-21): the contact surgery at step 2; without it the SDF's at step 4,
  // after the genus-1 fronts of steps 2 and 3 crossed themselves.
  auto self_intersecting_before_surgery = [](const Foliation& f) {
    int steps = 0;
    for (const FlowStep& s : f.flow.steps) {
      if (genus(s.surface) > 0 && detail::find_self_intersections(invert_mesh(s.surface)).pairs > 0) ++steps;
    }
    return steps;
  };
  SurgeryRun with = run_with_surgery(pinching_torus(), SurgeryCriterion::Sdf);
  check_surgeries(with, SurgeryCriterion::Sdf, "pinching torus");
  REQUIRE(with.run.flow.surgeries.size() == 1);
  CHECK(with.run.flow.surgeries[0].criterion == "contact");
  CHECK(with.run.flow.surgeries[0].step <= 3);
  CHECK(self_intersecting_before_surgery(with.run) == 0);
  check_nesting_except_surgery(with);

  FoliationOptions o;
  o.backend = "fem";
  o.fem.surgery.contact = false;
  Interrupter none;
  const Foliation without = foliate_mesh(pinching_torus(), o, none);
  CHECK(self_intersecting_before_surgery(without) > 0);
  // Those crossed genus-1 fronts enclose a genus-0 region once; the containment does not untangle them into it
  // (it did, measured: leaf 1 at 18 % of the diagonal from its front), so every leaf keeps its front's genus.
  for (const Leaf& leaf : without.leaves) {
    INFO("leaf " << leaf.index << " (step " << leaf.step << ")");
    CHECK(leaf.genus == genus(without.flow.steps[leaf.step].surface));
  }
}

TEST_CASE("a singularity the surgery cannot resolve ends the run with a solver error, the leaves kept", "[fem][surgery]") {
  // theta = 0.5 calls every face degenerate; removing them all leaves nothing to fill, so the removal never lowers
  // the genus while d > t2: after `patience` such steps the run stops.
  FoliationOptions o;
  o.backend = "fem";
  o.fem.surgery.criterion = SurgeryCriterion::Area;
  o.fem.surgery.theta = 0.5;
  o.fem.surgery.t1 = 0;
  o.fem.surgery.t2 = 1;
  o.fem.surgery.patience = 3;
  Interrupter none;
  const Foliation f = foliate_mesh(test_torus(), o, none);
  CHECK(f.flow.stop_reason == StopReason::SolverError);
  CHECK_THAT(f.flow.error, Catch::Contains("fem step 3 (surgery)") && Catch::Contains("cannot resolve"));
  CHECK(f.flow.steps.size() == 3);  // steps 0 to 2
  CHECK(f.leaves.size() >= 2);
  CHECK(f.flow.surgeries.empty());
}

TEST_CASE("a solid torus converges through an area surgery", "[fem][surgery][slow]") {
  // The area criterion fires late on this shape, and only from the plain inverted input (measured: step 168
  // of 175 at theta = 1e-5, never at 1e-6; from the refined input, the default, not within 200 steps:
  // docs/fem.md, "Known limitations").
  check_surgeries(run_with_surgery(test_torus(), SurgeryCriterion::Area, 1e-5, 0.0), SurgeryCriterion::Area,
                  "torus, area");
}

TEST_CASE("high-genus shapes converge to a sphere through surgeries that each lower the genus", "[fem][surgery][slow]") {
  // Built in code (mesh/shapes.hpp): genus 1 to 5; and the real meshes of genus 1 to 3.
  for (const char* name : {"torus", "double-torus", "plate3", "plate4", "plate5"}) {
    const SurgeryRun r = run_with_surgery(*builtin_shape(name), SurgeryCriterion::Sdf);
    check_surgeries(r, SurgeryCriterion::Sdf, name);
    check_nesting_except_surgery(r);
  }
  for (const char* name : {"knot1.off", "eight.off", "elephant.off"}) {
    const SurgeryRun r = run_with_surgery(read_mesh(test::real_mesh(name)), SurgeryCriterion::Sdf);
    check_surgeries(r, SurgeryCriterion::Sdf, name);
    if (std::string(name) != "knot1.off") check_nesting_except_surgery(r);
  }
}

TEST_CASE("knot1's leaves nest except across its surgery", "[fem][surgery][slow][!mayfail]") {
  // Not yet (docs/fem.md, "High genus"): the genus-1 fronts before the cut and the stubs of the cut handle after
  // it cross themselves (measured 2026-12-22 at 67059d4: 5 violations, the cut at step 32).
  check_nesting_except_surgery(run_with_surgery(read_mesh(test::real_mesh("knot1.off")), SurgeryCriterion::Sdf));
}
