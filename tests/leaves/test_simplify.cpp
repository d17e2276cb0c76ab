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

TEST_CASE("leaves far apart are decimated to the budget, within the chords' sagitta, and keep nesting",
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
    CHECK(r[k].mode == "decimated");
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

TEST_CASE("leaves closer than the chords' sagitta keep the detail that holds them apart", "[leaves]") {
  // Spheres 0.0015 apart: a 2000-face decimation sags by about 0.002 (above), so the outer one would dip below
  // the inner one. Every collapse that would meet a neighbour is refused, so both stop above the budget, and no
  // coarser than a free decimation to it.
  std::vector<SurfaceMesh> leaves = {make_sphere(1.0, 5), rotated(make_sphere(0.9985, 5), 0.2),
                                     rotated(make_sphere(0.7, 5), 0.4)};
  REQUIRE(violations(leaves) == 0);
  const std::vector<LeafSimplification> r = simplify_to(leaves, 2000);
  CHECK(violations(leaves) == 0);
  const double radius[3] = {1.0, 0.9985, 0.7};
  for (int k = 0; k < 3; ++k) {
    INFO("leaf " << k << ": " << r[k].faces_after << " faces");
    CHECK(r[k].mode == "decimated");
    CHECK(r[k].self_intersections == 0);
    CHECK(off_sphere(leaves[k], radius[k]) < 0.003 * radius[k]);  // the free decimation's bound, above
  }
  for (int k = 0; k < 2; ++k) {
    INFO("leaf " << k << ": " << r[k].faces_after << " faces");
    CHECK(r[k].faces_after > 2000);       // the neighbour stops it above the budget...
    CHECK(r[k].faces_after < 20480 / 2);  // ...but it still decimates
  }
  CHECK(std::abs(r[2].faces_after - 2000) <= 2);  // 0.3 inside: nothing stops it
}

TEST_CASE("a leaf keeps fine triangles only where its neighbour nearly touches it", "[leaves]") {
  // The inner sphere is off centre: it comes within 2e-4 of the outer one at +x, and 0.1 away at -x. The
  // outer leaf is free to reach the budget's level of detail away from the contact.
  std::vector<SurfaceMesh> leaves = {make_sphere(1.0, 6), rotated(make_sphere(0.95, 6, Vec3(0.0498, 0, 0)), 0.2)};
  REQUIRE(violations(leaves) == 0);
  const std::vector<LeafSimplification> r = simplify_to(leaves, 2000);
  CHECK(violations(leaves) == 0);
  for (int k = 0; k < 2; ++k) {
    INFO("leaf " << k << ": " << r[k].faces_after << " faces");
    CHECK(r[k].mode == "decimated");
    CHECK(r[k].faces_after < 3000);
    CHECK(r[k].self_intersections == 0);
  }
  // Mean triangle area near the contact (x > 0.98) and far from it (x < 0): the contact keeps smaller ones.
  const SurfaceMesh& outer = leaves[0];
  double near_area = 0, far_area = 0;
  int near = 0, far = 0;
  for (const Face& f : outer.faces) {
    const Vec3 &a = outer.vertices[f[0]], &b = outer.vertices[f[1]], &c = outer.vertices[f[2]];
    const double area = 0.5 * (b - a).cross(c - a).norm(), x = (a + b + c).x() / 3;
    if (x > 0.98) near_area += area, ++near;
    if (x < 0) far_area += area, ++far;
  }
  REQUIRE(near > 0);
  REQUIRE(far > 0);
  CHECK(near_area / near < 0.5 * far_area / far);
}

TEST_CASE("a decimation does not pass through a ridge narrower than its triangles", "[leaves]") {
  // A ridge of the inner sphere, one ring of vertices wide, reaches to 5e-4 below the outer one: the outer
  // leaf's triangles must not cut it, though they grow far wider than it.
  SurfaceMesh inner = rotated(make_sphere(0.9, 5), 0.2);
  for (Vec3& p : inner.vertices) {
    if (std::abs(p.z()) < 0.008 && p.x() > 0) p *= 0.9995 / p.norm();
  }
  std::vector<SurfaceMesh> leaves = {make_sphere(1.0, 5), inner};
  REQUIRE(violations(leaves) == 0);
  const std::vector<LeafSimplification> r = simplify_to(leaves, 500);
  CHECK(check_nesting(leaves[0], leaves[1], kEveryVertex).nested());
  for (int k = 0; k < 2; ++k) {
    INFO("leaf " << k);
    CHECK(r[k].mode == "decimated");
    CHECK(r[k].faces_after < 20480 / 4);
  }
}

TEST_CASE("a decimation neither swallows a small component of its neighbour nor meets its own sheets",
          "[leaves]") {
  // The inner leaf has a second, tiny component (radius 5e-4) 0.0015 below the outer sphere, narrower than the
  // outer's 500-face chords sag (about 0.005): without the enclosure test a collapse would leave it outside,
  // meeting no triangle. The outer leaf has two sheets 4e-4 apart: two spheres side by side.
  SurfaceMesh outer = make_sphere(0.5, 5, Vec3(-0.5002, 0, 0));
  const SurfaceMesh twin = make_sphere(0.5, 5, Vec3(0.5002, 0, 0));
  const int offset = int(outer.vertices.size());
  outer.vertices.insert(outer.vertices.end(), twin.vertices.begin(), twin.vertices.end());
  for (Face f : twin.faces) outer.faces.push_back({f[0] + offset, f[1] + offset, f[2] + offset});
  SurfaceMesh inner = rotated(make_sphere(0.4, 5, Vec3(-0.5002, 0, 0)), 0.2);
  const SurfaceMesh speck = make_sphere(0.0005, 1, Vec3(0.5002, 0, 0.498));
  const int base = int(inner.vertices.size());
  inner.vertices.insert(inner.vertices.end(), speck.vertices.begin(), speck.vertices.end());
  for (Face f : speck.faces) inner.faces.push_back({f[0] + base, f[1] + base, f[2] + base});
  std::vector<SurfaceMesh> leaves = {outer, inner};
  REQUIRE(check_nesting(leaves[0], leaves[1], kEveryVertex).nested());
  REQUIRE(detail::find_self_intersections(leaves[0]).pairs == 0);
  const std::vector<LeafSimplification> r = simplify_to(leaves, 500);
  CHECK(r[0].mode == "decimated");
  CHECK(r[0].faces_after < 40960 / 4);
  CHECK(check_nesting(leaves[0], leaves[1], kEveryVertex).nested());
  CHECK(detail::find_self_intersections(leaves[0]).pairs == 0);
  CHECK(connected_components(leaves[0]) == 2);
  CHECK(connected_components(leaves[1]) == 2);
}

TEST_CASE("leaf simplification answers an interrupt within a second", "[leaves][interrupt][resources]") {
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
