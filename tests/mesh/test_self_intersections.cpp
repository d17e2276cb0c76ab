#include <catch2/catch.hpp>
#include <algorithm>

#include "foliate/mesh/detail/self_intersections.hpp"
#include "foliate/mesh/shapes.hpp"
#include "test_support.hpp"

using namespace foliate;

namespace {

/// Two spheres of radius 1 whose centres are `offset` apart on x, as one mesh of two components.
SurfaceMesh two_spheres(int subdivisions, double offset) {
  SurfaceMesh a = make_sphere(1.0, subdivisions);
  const SurfaceMesh b = make_sphere(1.0, subdivisions, Vec3(offset, 0, 0));
  const int n = int(a.vertices.size());
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (const Face& f : b.faces) a.faces.push_back({f[0] + n, f[1] + n, f[2] + n});
  return a;
}

}  // namespace

TEST_CASE("the self-intersection test finds the faces where two spheres cross, and no others", "[mesh]") {
  // The spheres cross in the plane x = 0.5. Both polyhedra lie within their chord sag (under 0.001 at 4
  // subdivisions) inside the spheres, so every crossing point has |x - 0.5| < 0.001 and every face in a pair
  // reaches the band |x - 0.5| < 0.005.
  const SurfaceMesh m = two_spheres(4, 1.0);
  const detail::SelfIntersections s = detail::find_self_intersections(m);
  CHECK(s.pairs > 0);
  const std::vector<int> faces = detail::self_intersecting_faces(m, 1'000'000);
  REQUIRE_FALSE(faces.empty());
  for (int f : faces) {
    double lo = 1e9, hi = -1e9;
    for (int v : m.faces[f]) {
      lo = std::min(lo, m.vertices[v].x());
      hi = std::max(hi, m.vertices[v].x());
    }
    CHECK(lo < 0.505);
    CHECK(hi > 0.495);
  }
  CHECK(detail::find_self_intersections(two_spheres(4, 2.5)).pairs == 0);
}

TEST_CASE("the self-intersection test answers an interrupt within a second", "[mesh][interrupt][resources]") {
  // CGAL's test takes no visitor; it polls through the vertex point map every 4096 point reads.
  const SurfaceMesh m = two_spheres(6, 0.05);
  test::check_answers_interrupts([&](Interrupter& i) { detail::find_self_intersections(m, &i); }, 100);
  test::check_answers_interrupts([&](Interrupter& i) { detail::self_intersecting_faces(m, 1'000'000, &i); }, 100);
}
