#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "foliate/core/errors.hpp"
#include "foliate/inversion/inversion.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"

using namespace foliate;

namespace {
Vec3 random_point(std::mt19937& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  return Vec3(u(rng), u(rng), u(rng));
}
}  // namespace

TEST_CASE("inversion is an involution", "[inversion]") {
  std::mt19937 rng(1);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 x = random_point(rng, -3, 3);
    if (x.norm() < 1e-3) continue;
    // Round-off: inversion is an involution; the sphere images below are exact (1e-12 / 1e-14 are round-off).
    REQUIRE((invert(invert(x)) - x).norm() <= 1e-12 * x.norm());
  }
}

TEST_CASE("the unit sphere is fixed and the inside goes outside", "[inversion]") {
  std::mt19937 rng(2);
  for (int i = 0; i < 100; ++i) {
    const Vec3 u = random_point(rng, -1, 1).normalized();
    // Round-off: the unit sphere is fixed, |x| = 1/4 maps to |x| = 4 exactly.
    REQUIRE((invert(u) - u).norm() < 1e-14);
    REQUIRE(invert(0.25 * u).norm() == Approx(4.0));
  }
}

TEST_CASE("a sphere not through the origin maps to the predicted sphere", "[inversion]") {
  const Sphere s{Vec3(0.3, -0.1, 0.2), 0.2};
  const Sphere t = invert_sphere(s);
  const SurfaceMesh mesh = make_sphere(s.radius, 3, s.center);
  for (const Vec3& v : mesh.vertices) {
    // Round-off: spheres map to spheres exactly (invert_sphere).
    REQUIRE((invert(v) - t.center).norm() == Approx(t.radius).epsilon(1e-12));
  }
  // A sphere enclosing the origin too.
  const Sphere e{Vec3(0.1, 0.05, 0.0), 0.6};
  const Sphere te = invert_sphere(e);
  for (const Vec3& v : make_sphere(e.radius, 3, e.center).vertices) {
    REQUIRE((invert(v) - te.center).norm() == Approx(te.radius).epsilon(1e-12));
  }
}

TEST_CASE("the Jacobian preserves angles and matches finite differences", "[inversion]") {
  std::mt19937 rng(3);
  for (int i = 0; i < 200; ++i) {
    const Vec3 x = random_point(rng, -2, 2);
    if (x.norm() < 0.1) continue;
    const Vec3 a = random_point(rng, -1, 1), b = random_point(rng, -1, 1);
    const Vec3 ja = invert_vector(x, a), jb = invert_vector(x, b);
    const double cos0 = a.dot(b) / (a.norm() * b.norm());
    const double cos1 = ja.dot(jb) / (ja.norm() * jb.norm());
    // Round-off: the Jacobian is conformal (angles kept) with factor 1/|x|^2, exactly.
    REQUIRE(cos1 == Approx(cos0).margin(1e-12));
    // Conformal factor 1/|x|^2.
    REQUIRE(ja.norm() == Approx(a.norm() / x.squaredNorm()).epsilon(1e-12));
    const double h = 1e-6;
    const Vec3 fd = (invert(x + h * a) - invert(x - h * a)) / (2 * h);
    // Analytic: central differences with h = 1e-6 err by O(h^2) plus round-off eps / h = 2e-10.
    REQUIRE((fd - ja).norm() <= 1e-6 * ja.norm());
  }
}

TEST_CASE("inverted meshes are closed, outward and enclose the unit ball", "[inversion]") {
  SurfaceMesh shape = make_default_shape(3);
  for (Vec3& v : shape.vertices) v = 2.0 * v + Vec3(5, -1, 3);
  const Vec3 center(5, -1, 3);
  const Frame frame = make_frame(shape, center);
  // scale = margin 1.05 x the farthest vertex from the centre; 2 x 0.5 x 1.55 estimates the default shape's reach
  // (not computed here), so 0.1 is this test's own bound.
  REQUIRE(frame.scale == Approx(1.05 * 2.0 * 0.5 * 1.55).epsilon(0.1));

  const SurfaceMesh inv = to_inverted(shape, frame);
  REQUIRE(enclosed_volume(shape) > 0);
  REQUIRE(enclosed_volume(inv) > 0);  // kept vertex order is outward for the bounded side
  for (const Vec3& v : inv.vertices) REQUIRE(v.norm() > 1.0);  // the unit ball stays inside
  REQUIRE(genus(inv) == 0);

  // Outward normals of the inverted mesh point away from the source on average.
  const auto normals = vertex_normals(inv);
  double radial = 0;
  for (std::size_t i = 0; i < inv.vertices.size(); ++i) radial += normals[i].dot(inv.vertices[i].normalized());
  REQUIRE(radial > 0);

  const SurfaceMesh back = from_inverted(inv, frame);
  for (std::size_t i = 0; i < back.vertices.size(); ++i) {
    // Round-off: inverting back is exact.
    REQUIRE((back.vertices[i] - shape.vertices[i]).norm() < 1e-12);
  }
  REQUIRE(back.faces == shape.faces);
}

TEST_CASE("a centred sphere inverts to a centred sphere of reciprocal radius", "[inversion]") {
  const SurfaceMesh s = make_sphere(0.5, 3);
  const SurfaceMesh inv = invert_mesh(s);
  for (const Vec3& v : inv.vertices) REQUIRE(v.norm() == Approx(2.0));
  // Round-off: the unit-ball sphere of radius 1/2 inverts exactly to radius 2, volume times 64.
  REQUIRE(enclosed_volume(inv) == Approx(enclosed_volume(s) * 64.0).epsilon(1e-12));
}

TEST_CASE("frames reject meshes without extent and bad margins", "[inversion]") {
  SurfaceMesh point;
  point.vertices = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  point.faces = {{0, 1, 2}};
  REQUIRE_THROWS_AS(make_frame(point, Vec3::Zero()), InvalidInput);
  REQUIRE_THROWS_AS(make_frame(make_sphere(1, 1), Vec3::Zero(), FrameOptions{0.9}), UsageError);
}

TEST_CASE("refining an inverted mesh brings its flat triangles to the exact image", "[inversion]") {
  // A box around the origin, 0.2 from it on the -x side. The image of its face plane n.x = d is the
  // sphere through the origin with centre n / (2 d) and radius 1 / (2 |d|); the plain inversion's flat
  // triangles cut deep into those spheres near the origin.
  const Vec3 lo(-0.2, -0.4, -0.4), hi(0.5, 0.4, 0.4);
  SurfaceMesh box;
  for (int i = 0; i < 8; ++i) box.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  box.faces = {{0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}, {0, 1, 5}, {0, 5, 4},
               {2, 6, 7}, {2, 7, 3}, {0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}};
  REQUIRE(enclosed_volume(box) == Approx(0.7 * 0.8 * 0.8));
  // The face plane shared by a triangle's preimage (every refined triangle lies in one face of the box).
  const auto deviation = [&](const SurfaceMesh& m, const Face& f) {
    const Vec3 a = invert(m.vertices[f[0]]), b = invert(m.vertices[f[1]]), c = invert(m.vertices[f[2]]);
    for (int axis = 0; axis < 3; ++axis) {
      for (double d : {lo[axis], hi[axis]}) {
        if (std::abs(a[axis] - d) > 1e-9 || std::abs(b[axis] - d) > 1e-9 || std::abs(c[axis] - d) > 1e-9) continue;
        const Vec3 centre = Vec3::Unit(axis) / (2 * d);
        const Vec3 centroid = (m.vertices[f[0]] + m.vertices[f[1]] + m.vertices[f[2]]) / 3.0;
        return std::abs((centroid - centre).norm() - 1 / (2 * std::abs(d)));
      }
    }
    return -1.0;  // not in one face of the box
  };
  const auto worst = [&](const SurfaceMesh& m) {
    double w = 0;
    for (const Face& f : m.faces) {
      const double d = deviation(m, f);
      REQUIRE(d >= 0);
      w = std::max(w, d);
    }
    return w;
  };
  const SurfaceMesh plain = invert_mesh(box);
  const double tolerance = 0.01;
  REQUIRE(worst(plain) > 20 * tolerance);
  const SurfaceMesh refined = refine_inverted(plain, tolerance);
  // The promise (docs/levelset.md, grid build at tolerance h / 10): every edge's midpoint lies within the
  // tolerance of the image of its preimage's midpoint. 8 rounds shrink the departure 4^8-fold, so none is left.
  double worst_midpoint = 0;
  for (const Face& f : refined.faces)
    for (int k = 0; k < 3; ++k) {
      const Vec3 &a = refined.vertices[f[k]], &b = refined.vertices[f[(k + 1) % 3]];
      worst_midpoint = std::max(worst_midpoint, (invert(0.5 * (invert(a) + invert(b))) - 0.5 * (a + b)).norm());
    }
  CHECK(worst_midpoint <= tolerance);
  // Refined only as far as asked: halving an edge cuts its departure about fourfold, so the split edges
  // still depart by about a quarter of a value above the tolerance.
  CHECK(worst_midpoint > 0.2 * tolerance);
  // An edge whose midpoint is within the tolerance bounds its triangles' sag by about the same.
  CHECK(worst(refined) < 2 * tolerance);
  CHECK(genus(refined) == 0);
  CHECK(connected_components(refined) == 1);
  CHECK(enclosed_volume(refined) > enclosed_volume(plain));  // the flat triangles cut into the image
  CHECK(refined.faces.size() > 10 * plain.faces.size());
  REQUIRE_THROWS_AS(refine_inverted(plain, 0.0), UsageError);
}
