#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"

using namespace foliate;

TEST_CASE("sphere measures converge to the analytic values", "[mesh]") {
  const SurfaceMesh s = make_sphere(2.0, 5, Vec3(1, 2, 3));
  // Analytic: the subdivision-5 icosphere's volume / area fall short by 0.05 % / 0.03 %.
  REQUIRE(enclosed_volume(s) == Approx(4.0 / 3.0 * M_PI * 8).epsilon(2e-3));
  REQUIRE(surface_area(s) == Approx(4 * M_PI * 4).epsilon(2e-3));
  REQUIRE(genus(s) == 0);
  REQUIRE(connected_components(s) == 1);
  REQUIRE(euler_characteristic(s) == 2);
}

TEST_CASE("torus is genus 1, outward, with the analytic volume", "[mesh]") {
  const SurfaceMesh t = make_torus(1.0, 0.3, 96, 48);
  REQUIRE(genus(t) == 1);
  // Analytic: the 96 x 48 polygon's volume falls short by about (2 pi / 48)^2 / 6 + (2 pi / 96)^2 / 6 = 0.36 %.
  REQUIRE(enclosed_volume(t) == Approx(2 * M_PI * M_PI * 1.0 * 0.09).epsilon(5e-3));
}

TEST_CASE("two disjoint spheres: components and flipped orientation", "[mesh]") {
  SurfaceMesh a = make_sphere(1, 2);
  const SurfaceMesh b = make_sphere(1, 2, Vec3(5, 0, 0));
  const int offset = int(a.vertices.size());
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (Face f : b.faces) a.faces.push_back({f[0] + offset, f[1] + offset, f[2] + offset});
  REQUIRE(connected_components(a) == 2);
  REQUIRE(genus(a) == 0);
  const double v = enclosed_volume(a);
  flip_orientation(a);
  REQUIRE(enclosed_volume(a) == Approx(-v));
}

TEST_CASE("default shape is genus 0, star-shaped and non-convex", "[mesh]") {
  const SurfaceMesh m = make_default_shape(4);
  REQUIRE(genus(m) == 0);
  REQUIRE(enclosed_volume(m) > 0);
  // Star-shaped about the origin: every face is seen from the origin from its outer side.
  for (const Face& f : m.faces) {
    const Vec3 n = (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]);
    REQUIRE(n.dot(m.vertices[f[0]]) > 0);
  }
  // Non-convex: some vertex lies strictly outside the plane of a face of its own neighbourhood,
  // i.e. the volume is clearly below that of the convex hull's bounding sphere estimate; test a dent directly.
  int concave_edges = 0;
  const auto normals = vertex_normals(m);
  for (const Face& f : m.faces) {
    for (int k = 0; k < 3; ++k) {
      const Vec3 d = m.vertices[f[(k + 1) % 3]] - m.vertices[f[k]];
      if (d.dot(normals[f[(k + 1) % 3]] - normals[f[k]]) < -1e-9 * d.squaredNorm()) ++concave_edges;
    }
  }
  REQUIRE(concave_edges > 50);
}

TEST_CASE("edge-connected components count sheets that touch at a vertex apart", "[mesh]") {
  // Two tetrahedra sharing vertex 0 only: one piece through vertices, two through edges.
  SurfaceMesh m;
  m.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1),
                Vec3(-1, 0, 0), Vec3(0, -1, 0), Vec3(0, 0, -1)};
  m.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {0, 4, 5}, {0, 6, 4}, {0, 5, 6}, {4, 6, 5}};
  CHECK(connected_components(m) == 1);
  CHECK(edge_connected_components(m) == 2);
  CHECK(edge_connected_components(make_sphere(1.0, 2)) == 1);
  SurfaceMesh apart = make_sphere(1.0, 1);
  const SurfaceMesh other = make_sphere(1.0, 1, Vec3(3, 0, 0));
  const int n = int(apart.vertices.size());
  apart.vertices.insert(apart.vertices.end(), other.vertices.begin(), other.vertices.end());
  for (Face f : other.faces) apart.faces.push_back({f[0] + n, f[1] + n, f[2] + n});
  CHECK(connected_components(apart) == 2);
  CHECK(edge_connected_components(apart) == 2);
}

TEST_CASE("count_nonmanifold_edges is 0 on a closed mesh and counts open and doubled edges", "[mesh]") {
  SurfaceMesh s = make_sphere(1, 2);
  REQUIRE(count_nonmanifold_edges(s) == 0);
  // A removed face leaves its three edges used once.
  s.faces.pop_back();
  REQUIRE(count_nonmanifold_edges(s) == 3);
  // A face turned over is used twice in one direction along its three edges.
  SurfaceMesh t = make_sphere(1, 2);
  std::swap(t.faces[0][0], t.faces[0][1]);
  REQUIRE(count_nonmanifold_edges(t) == 3);
}

TEST_CASE("an implicit sphere is closed, on the sphere, with the analytic volume", "[mesh]") {
  const double r = 0.7, h = 0.05;
  const SurfaceMesh s = make_implicit_surface([&](const Vec3& p) { return p.norm() - r; }, Vec3::Constant(-r),
                                              Vec3::Constant(r), h);
  REQUIRE(count_nonmanifold_edges(s) == 0);
  CHECK(genus(s) == 0);
  CHECK(connected_components(s) == 1);
  double off = 0;
  for (const Vec3& p : s.vertices) off = std::max(off, std::abs(p.norm() - r));
  CHECK(off < 1e-3 * r);  // the Newton projection of the smoothing
  // Inscribed flat faces of edge ~h fall short of the ball by about h^2 / (4 r) in depth: under 1 %.
  CHECK(enclosed_volume(s) == Approx(4.0 / 3.0 * M_PI * r * r * r).epsilon(0.01));
  // No sliver: the samples pushed 0.2 h off zero keep every face's area above a fixed fraction of h^2.
  double smallest = 1e300;
  for (const Face& f : s.faces) {
    smallest = std::min(smallest, 0.5 * (s.vertices[f[1]] - s.vertices[f[0]]).cross(s.vertices[f[2]] - s.vertices[f[0]]).norm());
  }
  CHECK(smallest > 1e-3 * h * h);
}

TEST_CASE("holed plates and the double torus have the genus of their holes", "[mesh]") {
  const std::vector<PlateHole> holes{{-0.28, 0, 0.12}, {0.02, 0.04, 0.09}, {0.28, -0.05, 0.06}};
  for (std::size_t n = 1; n <= holes.size(); ++n) {
    const SurfaceMesh plate =
        make_holed_plate(Vec3(0.5, 0.3, 0.06), std::vector<PlateHole>(holes.begin(), holes.begin() + n), 0.035);
    INFO(n << " holes");
    REQUIRE(count_nonmanifold_edges(plate) == 0);
    CHECK(genus(plate) == int(n));
    CHECK(connected_components(plate) == 1);
    CHECK(enclosed_volume(plate) > 0);
  }
  for (const auto& [name, g] : {std::pair<const char*, int>{"plate4", 4}, {"plate5", 5}}) {
    INFO(name);
    const SurfaceMesh plate = *builtin_shape(name);
    REQUIRE(count_nonmanifold_edges(plate) == 0);
    CHECK(genus(plate) == g);
    CHECK(connected_components(plate) == 1);
  }
  const SurfaceMesh two = make_double_torus(0.25, 0.1, 0.045);
  REQUIRE(count_nonmanifold_edges(two) == 0);
  CHECK(genus(two) == 2);
  CHECK(connected_components(two) == 1);
}

TEST_CASE("builtin limbs: a genus-0 solid whose three thin limbs reach far from its body", "[mesh]") {
  const SurfaceMesh m = *builtin_shape("limbs");
  REQUIRE(count_nonmanifold_edges(m) == 0);
  CHECK(genus(m) == 0);
  CHECK(connected_components(m) == 1);
  // Analytic: the ball of radius 0.3 and three capsules of radius 0.05 and length 0.95 (the blends add a
  // little near the body): the volume lies between the union's parts and their sum plus the blends' share.
  const double ball = 4.0 / 3.0 * M_PI * 0.027, limb = M_PI * 0.0025 * (0.95 - 0.3) + 2.0 / 3.0 * M_PI * 1.25e-4;
  CHECK(enclosed_volume(m) > 0.97 * (ball + 3 * limb));
  CHECK(enclosed_volume(m) < 1.1 * (ball + 3 * limb));
  // The limbs end 0.95 + 0.05 from the centre, within the surface's chord error.
  double reach = 0;
  for (const Vec3& v : m.vertices) reach = std::max(reach, v.norm());
  CHECK(reach == Approx(1.0).epsilon(0.01));
}
