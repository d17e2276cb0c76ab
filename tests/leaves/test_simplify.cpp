#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>

#include "foliate/core/errors.hpp"
#include "foliate/leaves/simplify.hpp"
#include "foliate/mesh/detail/self_intersections.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/metrics/nesting.hpp"
#include "test_support.hpp"

using namespace foliate;
using test::rotated;

namespace {

std::vector<LeafSimplification> simplify_to(std::vector<SurfaceMesh>& leaves, int faces) {
  SimplifyOptions o;
  o.target_faces = faces;
  Interrupter never;
  return simplify_leaves(leaves, o, never);
}

int violations(const std::vector<SurfaceMesh>& leaves) {
  int n = 0;
  for (std::size_t k = 0; k + 1 < leaves.size(); ++k) n += !check_nesting(leaves[k], leaves[k + 1], kEveryVertex).nested();
  return n;
}

// Largest distance of a vertex from the sphere of radius r about the origin.
double off_sphere(const SurfaceMesh& m, double r) {
  double d = 0;
  for (const Vec3& p : m.vertices) d = std::max(d, std::abs(p.norm() - r));
  return d;
}

}  // namespace

TEST_CASE("leaf simplification refuses budgets that are not a mesh", "[leaves]") {
  for (int faces : {-1, 1, 3}) {
    SimplifyOptions o;
    o.target_faces = faces;
    CHECK_THROWS_AS(check_options(o), UsageError);
  }
  SimplifyOptions o;
  o.target_faces = 1000;
  o.distance_samples = 0;
  CHECK_THROWS_AS(check_options(o), UsageError);
}

TEST_CASE("leaves far apart are decimated freely to the budget, within the chords' sagitta, and keep nesting",
          "[leaves]") {
  // Three spheres of 81920 faces, 0.1 apart: a 2000-face sphere's chords sag by about 0.003, far below the gaps.
  std::vector<SurfaceMesh> leaves = {make_sphere(1.0, 6), rotated(make_sphere(0.9, 6), 0.2),
                                     rotated(make_sphere(0.8, 6), 0.4), make_sphere(0.1, 1)};
  REQUIRE(violations(leaves) == 0);
  const SurfaceMesh small = leaves[3];
  const std::vector<LeafSimplification> r = simplify_to(leaves, 2000);
  REQUIRE(r.size() == 4);
  CHECK(violations(leaves) == 0);
  const double radius[3] = {1.0, 0.9, 0.8};
  const double diagonal = 2 * std::sqrt(3.0);
  for (int k = 0; k < 3; ++k) {
    INFO("leaf " << k);
    CHECK(r[k].mode == "free");
    CHECK(r[k].faces_before == 81920);
    CHECK(r[k].faces_after == int(leaves[k].faces.size()));
    CHECK(std::abs(r[k].faces_after - 2000) <= 2);
    CHECK(genus(leaves[k]) == 0);
    CHECK(r[k].self_intersections == 0);
    CHECK(detail::find_self_intersections(leaves[k]).pairs == 0);
    // Analytic: 2000 near-equilateral faces on a sphere of radius r have edges of about 0.11 r, whose triangles
    // sag by about (0.11 r)^2 / 6 = 0.002 r below it; the quadrics place vertices outside it by about as much.
    CHECK(r[k].deviation > 0);
    CHECK(r[k].deviation < 0.005 * radius[k] / diagonal);
    CHECK(off_sphere(leaves[k], radius[k]) < 0.003 * radius[k]);
  }
  // A leaf within the budget is not touched.
  CHECK(r[3].mode == "none");
  CHECK(r[3].faces_after == 80);
  CHECK(r[3].deviation == 0);
  CHECK(leaves[3].vertices == small.vertices);
}

TEST_CASE("leaves closer than the chords' sagitta fall back to collapses bounded by the clearance", "[leaves]") {
  // Spheres 0.0015 apart: a free 2000-face decimation sags by about 0.002 (above), so the outer one dips below
  // the inner one's vertices. The bounded decimation keeps each within 0.4 of the clearance (6e-4) of its
  // sphere at samples, which takes more faces than the budget.
  std::vector<SurfaceMesh> leaves = {make_sphere(1.0, 5), rotated(make_sphere(0.9985, 5), 0.2),
                                     rotated(make_sphere(0.7, 5), 0.4)};
  REQUIRE(violations(leaves) == 0);
  const std::vector<LeafSimplification> r = simplify_to(leaves, 2000);
  CHECK(violations(leaves) == 0);
  CHECK(r[0].mode == "bounded");
  CHECK(r[1].mode == "bounded");
  CHECK(r[2].mode == "free");  // 0.3 inside: its free decimation nests
  CHECK(std::abs(r[2].faces_after - 2000) <= 2);
  const double diagonal = 2 * std::sqrt(3.0);
  for (int k = 0; k < 2; ++k) {
    INFO("leaf " << k << ": " << r[k].faces_after << " faces");
    CHECK(r[k].faces_after > 2000);      // the bound stops it above the budget...
    CHECK(r[k].faces_after < 20480 / 2);  // ...but it still decimates
    // The bound, 0.4 of the clearance 0.0015 at samples; the symmetric distance also counts the unsimplified
    // leaf's distance to the triangles and what lies between samples (measured: 0.53 of the clearance).
    CHECK(r[k].deviation < 0.6 * 0.0015 / diagonal);
    CHECK(r[k].self_intersections == int(detail::find_self_intersections(leaves[k]).pairs));
  }
  CHECK(off_sphere(leaves[0], 1.0) < 0.6 * 0.0015);
  CHECK(off_sphere(leaves[1], 0.9985) < 0.6 * 0.0015);
}

TEST_CASE("a bounded decimation does not pass through a ridge narrower than its samples", "[leaves]") {
  // A ridge of the inner sphere, one ring of vertices wide, reaches to 5e-4 below the outer one. The outer
  // leaf's triangles are sampled about a third of their edge apart, several times the ridge's width; the exact
  // test against the unsimplified inner leaf keeps them off it, so the pair nests without being kept whole.
  SurfaceMesh inner = rotated(make_sphere(0.9, 5), 0.2);
  for (Vec3& p : inner.vertices) {
    if (std::abs(p.z()) < 0.008 && p.x() > 0) p *= 0.9995 / p.norm();
  }
  std::vector<SurfaceMesh> leaves = {make_sphere(1.0, 5), inner};
  REQUIRE(violations(leaves) == 0);
  const std::vector<LeafSimplification> r = simplify_to(leaves, 500);
  CHECK(violations(leaves) == 0);
  for (int k = 0; k < 2; ++k) {
    INFO("leaf " << k);
    CHECK(r[k].mode == "bounded");
    CHECK(r[k].faces_after < 20480 / 4);
  }
}

TEST_CASE("leaf simplification answers an interrupt within a second", "[leaves][interrupt]") {
  // An interrupter that asks to stop 0.3 s into the decimation of a large leaf.
  struct Timed : Interrupter {
    std::chrono::steady_clock::time_point begin = std::chrono::steady_clock::now();
    bool wasInterrupted(int) override { return std::chrono::steady_clock::now() - begin > std::chrono::milliseconds(300); }
  };
  std::vector<SurfaceMesh> leaves = {make_sphere(1.0, 7), rotated(make_sphere(0.9, 7), 0.2)};
  SimplifyOptions o;
  o.target_faces = 1000;
  Timed timed;
  CHECK_THROWS_AS(simplify_leaves(leaves, o, timed), Interrupted);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - timed.begin).count();
  CHECK(seconds < 1.3);
}
