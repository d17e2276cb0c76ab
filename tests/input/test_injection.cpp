#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "foliate/core/errors.hpp"
#include "foliate/input/injection.hpp"
#include "foliate/input/io.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "test_support.hpp"

using namespace foliate;

namespace {

/// Distance from p to the surface of the torus about the z axis (exact, for comparing with the mesh).
double torus_signed_distance(const Vec3& p, double major, double minor) {
  const double q = std::hypot(std::hypot(p.x(), p.y()) - major, p.z());
  return q - minor;
}

}  // namespace

TEST_CASE("is_inside agrees with the analytic test on a sphere and a torus", "[mesh][injection]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Vec3 c(0.3, -0.2, 0.5);
  const double r = 1.5;
  const SurfaceMesh sphere = make_sphere(r, 4, c);
  // The mesh is inscribed in the sphere: points within a thin shell of the surface are ambiguous.
  // Analytic: the subdivision-4 icosphere's sagitta is 1.1e-3 r, so 2e-3 r covers the polygon.
  const double shell = 2e-3 * r;
  int tested = 0;
  for (int i = 0; i < 300; ++i) {
    const Vec3 p = c + 2.0 * r * Vec3(u(rng), u(rng), u(rng));
    const double d = (p - c).norm() - r;
    if (std::abs(d) < shell) continue;
    ++tested;
    REQUIRE(is_inside(sphere, p) == (d < 0));
  }
  REQUIRE(tested > 250);
  const SurfaceMesh torus = make_torus(1.0, 0.4, 96, 48);
  tested = 0;
  int inside = 0;
  for (int i = 0; i < 300; ++i) {
    const Vec3 p(1.6 * u(rng), 1.6 * u(rng), 0.6 * u(rng));
    const double d = torus_signed_distance(p, 1.0, 0.4);
    // Analytic: the 96 x 48 torus's chords sag at most 1.4 (1 - cos(pi/96)) + 0.4 (1 - cos(pi/48)) = 1.6e-3.
    if (std::abs(d) < 5e-3) continue;
    ++tested;
    inside += d < 0;
    REQUIRE(is_inside(torus, p) == (d < 0));
  }
  REQUIRE(inside > 30);                      // the test meets both sides
  REQUIRE(!is_inside(torus, Vec3::Zero()));  // the hole
  // Either orientation: an inward mesh gives winding number -1.
  SurfaceMesh inward = sphere;
  flip_orientation(inward);
  REQUIRE(is_inside(inward, c));
}

TEST_CASE("distance_to_surface is the exact point-triangle distance", "[mesh][injection]") {
  SurfaceMesh tet;
  tet.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  tet.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  // Exact distances (Approx: round-off only).
  REQUIRE(distance_to_surface(tet, Vec3(0.1, 0.1, 0.1)) == Approx(0.1));
  REQUIRE(distance_to_surface(tet, Vec3(-1, -1, -1)) == Approx(std::sqrt(3.0)));   // a vertex
  REQUIRE(distance_to_surface(tet, Vec3(0.5, -1, -1)) == Approx(std::sqrt(2.0)));  // an edge
  REQUIRE(distance_to_surface(tet, Vec3(1, 1, 1)) == Approx(2 / std::sqrt(3.0)));  // the slanted face
  const SurfaceMesh sphere = make_sphere(2.0, 5);
  // Analytic: the subdivision-5 polygon lies within 3e-4 r = 6e-4 of the sphere, 4e-4 of 1.5.
  REQUIRE(distance_to_surface(sphere, Vec3(0.5, 0, 0)) == Approx(1.5).epsilon(1e-3));
}

TEST_CASE("default point: centre of spheres and ellipsoids", "[mesh][injection]") {
  const Vec3 c(3.0, -1.0, 2.0);
  const double r = 0.7;
  const SurfaceMesh sphere = make_sphere(r, 4, c);
  const Vec3 p = default_injection_point(sphere);
  // 0.02 r: this test's own bound (a grid cell is 1/32 of r here, the compass search refines within it); no documented
  // figure.
  REQUIRE((p - c).norm() < 0.02 * r);
  const SurfaceMesh ellipsoid = make_ellipsoid(Vec3(2.0, 1.0, 0.5), 4, c);
  const Vec3 q = default_injection_point(ellipsoid);
  // The deepest point of an ellipsoid is its centre, at depth equal to the smallest semi-axis.
  // Analytic: depth 0.5 at the centre less the polygon (sagitta 1.1e-3 of 2.0); the depth is flat along x, so q moves
  // more there (0.1).
  REQUIRE(distance_to_surface(ellipsoid, q) > 0.98 * 0.5);
  REQUIRE(std::abs(q.z() - c.z()) < 0.02);
  REQUIRE((q - c).norm() < 0.1);
}

TEST_CASE("default point on the default shape and a torus is deep inside", "[mesh][injection]") {
  const SurfaceMesh shape = make_default_shape(4);
  const Vec3 p = default_injection_point(shape);
  REQUIRE(is_inside(shape, p));
  const double depth = distance_to_surface(shape, p);
  // Honest check against a brute-force search: no point of a fine random sample inside is deeper.
  std::mt19937 rng(3);
  const BoundingBox box = bounding_box(shape);
  std::uniform_real_distribution<double> ux(box.min.x(), box.max.x()), uy(box.min.y(), box.max.y()),
      uz(box.min.z(), box.max.z());
  double sampled = 0;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 q(ux(rng), uy(rng), uz(rng));
    if (is_inside(shape, q)) sampled = std::max(sampled, distance_to_surface(shape, q));
  }
  INFO("default point depth " << depth << ", best of 3000 random inside points " << sampled);
  // 0.999: the compass search ends at a local maximum; this test's own bound against 3000 samples.
  REQUIRE(depth >= 0.999 * sampled);
  REQUIRE_NOTHROW(check_injection_point(shape, p));

  // A torus: the deepest points form the core circle, at depth = the tube radius.
  const SurfaceMesh torus = make_torus(1.0, 0.3, 96, 48);
  const Vec3 t = default_injection_point(torus);
  // Analytic: depth 0.3 on the core circle less the 96 x 48 chords (1.3e-3); 0.97 and 0.03: within a grid cell (2.6 /
  // 64 = 0.04), refined by the compass search; this test's own bounds.
  REQUIRE(distance_to_surface(torus, t) > 0.97 * 0.3);
  REQUIRE(std::abs(std::hypot(t.x(), t.y()) - 1.0) < 0.03);
  REQUIRE(std::abs(t.z()) < 0.03);
}

TEST_CASE("check_injection_point rejects outside and on-surface points", "[mesh][injection]") {
  const SurfaceMesh sphere = make_sphere(1.0, 3);
  REQUIRE_NOTHROW(check_injection_point(sphere, Vec3(0.2, 0.1, -0.3)));
  auto message = [&](const Vec3& p) {
    try {
      check_injection_point(sphere, p);
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string outside = message(Vec3(2, 0, 0));
  REQUIRE(outside.find("is outside the mesh") != std::string::npos);
  REQUIRE(outside.find("(2, 0, 0)") != std::string::npos);
  REQUIRE(outside.find("bounding box") != std::string::npos);
  const std::string on = message(sphere.vertices[5]);
  REQUIRE(on.find("lies on the surface") != std::string::npos);
  // The documented threshold (docs/input.md): closer than 1e-6 x the bounding-box diagonal is on the surface.
  // Along the inward normal of a face's centroid the distance to the surface is exactly the offset.
  const Face& f = sphere.faces[0];
  const Vec3 a = sphere.vertices[f[0]], b = sphere.vertices[f[1]], c = sphere.vertices[f[2]];
  const Vec3 centroid = (a + b + c) / 3.0;
  const Vec3 inward = -(b - a).cross(c - a).normalized();
  const double diagonal = bounding_box(sphere).diagonal();
  REQUIRE(message(centroid + 0.5e-6 * diagonal * inward).find("lies on the surface") != std::string::npos);
  REQUIRE(message(centroid + 2e-6 * diagonal * inward).empty());
  REQUIRE(message(Vec3(std::nan(""), 0, 0)).find("not finite") != std::string::npos);
  // Inside the bounding box but outside the solid: the hole of a torus.
  const SurfaceMesh torus = make_torus(1.0, 0.3, 48, 24);
  REQUIRE_THROWS_AS(check_injection_point(torus, Vec3::Zero()), InvalidInput);
  // A flat mesh has no interior to search.
  SurfaceMesh flat;
  flat.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  flat.faces = {{0, 1, 2}, {0, 2, 1}};
  REQUIRE_THROWS_AS(default_injection_point(flat), InvalidInput);
}

TEST_CASE("default point on real meshes is inside and deep", "[mesh][injection][real]") {
  for (const char* name : {"armadillo.off", "knot1.off", "elephant.off"}) {
    const SurfaceMesh m = read_mesh(test::real_mesh(name));
    const Vec3 p = default_injection_point(m);
    const double depth = distance_to_surface(m, p);
    INFO(name << ": " << m.faces.size() << " faces, depth " << depth
              << ", bbox diagonal " << bounding_box(m).diagonal());
    REQUIRE(is_inside(m, p));
    // 1e-3: above the 1e-6 x diagonal an injection point must keep from the surface (docs/input.md); this test's own
    // margin.
    REQUIRE(depth > 1e-3 * bounding_box(m).diagonal());
    // No grid centre one cell away is deeper: the refinement found a local maximum.
    const double h = bounding_box(m).diagonal() / 64;
    for (const Vec3& dir :
         {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)}) {
      const Vec3 q = p + 0.25 * h * dir;
      if (is_inside(m, q)) REQUIRE(distance_to_surface(m, q) <= depth * (1 + 1e-3));
    }
  }
}
