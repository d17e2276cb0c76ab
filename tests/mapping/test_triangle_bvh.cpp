#include <catch2/catch.hpp>
#include <random>

#include "foliate/mapping/detail/triangle_bvh.hpp"
#include "foliate/mesh/shapes.hpp"

using namespace foliate;
using detail::TriangleBvh;

TEST_CASE("the triangle tree's closest points agree with brute force", "[mapping]") {
  const SurfaceMesh mesh = make_default_shape(3);
  const TriangleBvh tree(mesh);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    double brute = 1e300;
    for (const Face& f : mesh.faces) {
      Vec3 b;
      const Vec3 q = closest_point_on_triangle(p, mesh.vertices[f[0]], mesh.vertices[f[1]], mesh.vertices[f[2]], &b);
      brute = std::min(brute, (q - p).norm());
      // Barycentric coordinates reproduce the closest point.
      // Round-off: the barycentric coordinates reproduce the closest point.
      REQUIRE((b[0] * mesh.vertices[f[0]] + b[1] * mesh.vertices[f[1]] + b[2] * mesh.vertices[f[2]] - q).norm() < 1e-12);
    }
    const TriangleBvh::Closest c = tree.closest(p);
    // Round-off: the BVH and the brute force evaluate the same point-triangle distance.
    REQUIRE(c.distance == Approx(brute).margin(1e-14));
  }
}

TEST_CASE("rays and inside tests on a sphere match the analytic answer", "[mapping]") {
  const SurfaceMesh sphere = make_sphere(1.0, 4);
  const TriangleBvh tree(sphere);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.3, 1.3);
  int checked = 0;
  for (int i = 0; i < 500; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    // Away from the polygonal approximation band (radius in [0.995, 1]).
    // Analytic: the subdivision-4 polygon lies between radius 0.9989 and 1 (sagitta 1.1e-3).
    if (std::abs(p.norm() - 0.9975) < 0.01) continue;
    REQUIRE(tree.inside(p) == (p.norm() < 0.9975));
    ++checked;
  }
  REQUIRE(checked > 400);
  // From the centre every ray leaves the sphere once, at radius ~1; from outside, towards it, twice.
  const TriangleBvh::Hit h = tree.first_hit(Vec3::Zero(), Vec3(0.3, -0.2, 0.9));
  REQUIRE(h.face >= 0);
  // Analytic: the hit lies on the polygon, within its sagitta (1.1e-3) of radius 1.
  REQUIRE((h.t * Vec3(0.3, -0.2, 0.9)).norm() == Approx(1.0).margin(0.006));
  REQUIRE(tree.all_hits(Vec3(3, 0.01, 0.02), Vec3(-1, 0, 0)).size() == 2);
  REQUIRE(tree.all_hits(Vec3(3, 0.01, 0.02), Vec3(1, 0, 0)).empty());
}
