// Marching tetrahedra: closed, consistently oriented surfaces of the right volume and genus, and exact
// nesting of the surfaces of strictly ordered fields, grid-scale noise included.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>

#include <Eigen/Dense>

#include "foliate/mesh/marching_tetrahedra.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/metrics/nesting.hpp"

using namespace foliate;

namespace {

std::vector<std::array<int, 3>> box_cubes(int lo, int hi) {
  std::vector<std::array<int, 3>> cubes;
  for (int z = lo; z < hi; ++z)
    for (int y = lo; y < hi; ++y)
      for (int x = lo; x < hi; ++x) cubes.push_back({x, y, z});
  return cubes;
}

// Every undirected edge used exactly once in each direction: closed, manifold, consistently oriented.
bool closed_and_oriented(const SurfaceMesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (const Face& f : m.faces)
    for (int k = 0; k < 3; ++k) ++directed[{f[k], f[(k + 1) % 3]}];
  for (const auto& [e, n] : directed) {
    if (n != 1) return false;
    const auto back = directed.find({e.second, e.first});
    if (back == directed.end() || back->second != 1) return false;
  }
  return true;
}

// Deterministic grid-scale noise in [-1, 1].
float noise(int i, int j, int k) {
  unsigned h = unsigned(i) * 73856093u ^ unsigned(j) * 19349663u ^ unsigned(k) * 83492791u;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return float(h % 20001u) / 10000.f - 1.f;
}

}  // namespace

TEST_CASE("marching tetrahedra: a sphere comes out closed, oriented, of genus 0 and the right volume", "[levelset]") {
  const double r = 9.3, h = 0.1;
  const Vec3 c(0.21, -0.13, 0.37);
  const auto f = [&](int i, int j, int k) { return float((Vec3(i, j, k) - c).norm() - r); };
  const SurfaceMesh m = marching_tetrahedra(box_cubes(-12, 12), f, h);
  REQUIRE(closed_and_oriented(m));
  REQUIRE(connected_components(m) == 1);
  REQUIRE(genus(m) == 0);
  // The chords lie inside the sphere: a little less than the exact volume.
  const double exact = 4.0 / 3.0 * M_PI * std::pow(r * h, 3);
  // Spec: docs/levelset.md Tests, within 1 % of (and below) the exact volume (measured 0.58 % below, 2473d2f).
  REQUIRE(enclosed_volume(m) == Approx(exact).epsilon(0.01));
  REQUIRE(enclosed_volume(m) < exact);
}

TEST_CASE("marching tetrahedra: a solid torus has genus 1", "[levelset]") {
  const double R = 8.0, a = 3.0;
  const auto f = [&](int i, int j, int k) {
    const double q = std::hypot(double(i) + 0.3, double(j) - 0.2) - R;
    return float(std::hypot(q, double(k) + 0.1) - a);
  };
  const SurfaceMesh m = marching_tetrahedra(box_cubes(-13, 13), f, 1.0);
  REQUIRE(closed_and_oriented(m));
  REQUIRE(genus(m) == 1);
}

TEST_CASE("marching tetrahedra: strictly ordered fields give nested surfaces, even with grid-scale noise",
          "[levelset]") {
  // A bumpy sphere whose bumps are a third of a voxel, and a copy pushed out by 1e-3 voxels at every
  // lattice point: the zero sets of their interpolants are disjoint, so the surfaces must not meet.
  const double r = 7.6;
  const auto phi = [&](int i, int j, int k) { return float(Vec3(i, j, k).norm() - r) + 0.33f * noise(i, j, k); };
  const auto psi = [&](int i, int j, int k) { return phi(i, j, k) - 1e-3f; };
  const auto cubes = box_cubes(-10, 10);
  const SurfaceMesh inner = marching_tetrahedra(cubes, phi, 1.0);
  const SurfaceMesh outer = marching_tetrahedra(cubes, psi, 1.0);
  REQUIRE(closed_and_oriented(inner));
  REQUIRE(closed_and_oriented(outer));
  const NestingCheck c = check_nesting(outer, inner, kEveryVertex);
  CHECK_FALSE(c.surfaces_intersect);
  CHECK(c.inner_inside);
}

TEST_CASE("marching tetrahedra: kuhn_interpolate is the interpolant whose zero set is extracted", "[levelset]") {
  const auto phi = [&](int i, int j, int k) { return float(Vec3(i, j, k).norm() - 4.3) + 0.33f * noise(i, j, k); };
  // The samples at lattice points, and linear functions reproduced exactly anywhere.
  // Analytic: exact at lattice points and for linear fields; 1e-6 / 1e-5 are float round-off (the grid is float).
  CHECK(kuhn_interpolate(phi, Vec3(2, -1, 3)) == Approx(phi(2, -1, 3)).margin(1e-6));
  const auto linear = [](int i, int j, int k) { return float(0.5 * i - 2.0 * j + 0.25 * k + 1.0); };
  for (const Vec3& x : {Vec3(0.3, 0.9, 0.1), Vec3(-2.7, 1.05, 3.5), Vec3(0.99, 0.5, 0.01)}) {
    CHECK(kuhn_interpolate(linear, x) == Approx(0.5 * x.x() - 2.0 * x.y() + 0.25 * x.z() + 1.0).margin(1e-5));
  }
  // Zero at every vertex of the extracted surface and at its face centroids (the zero set is planar in
  // each tetrahedron), so the surface is exactly its zero set.
  const SurfaceMesh m = marching_tetrahedra(box_cubes(-7, 7), phi, 1.0);
  REQUIRE(!m.faces.empty());
  double worst = 0;
  for (const Vec3& v : m.vertices) worst = std::max(worst, std::abs(kuhn_interpolate(phi, v)));
  for (const Face& f : m.faces) {
    const Vec3 c = (m.vertices[f[0]] + m.vertices[f[1]] + m.vertices[f[2]]) / 3.0;
    worst = std::max(worst, std::abs(kuhn_interpolate(phi, c)));
  }
  // Analytic: the interpolant is 0 on the extracted surface (linear on each Kuhn tet); 1e-5 is float round-off.
  CHECK(worst < 1e-5);
}

TEST_CASE("marching tetrahedra: the Kuhn pieces of a triangle tile it, and hold the interpolant's maximum",
          "[levelset]") {
  // A triangle across several cubes, with no vertex on the lattice.
  const std::array<Vec3, 3> t = {Vec3(0.21, 0.37, 0.55), Vec3(4.63, 1.18, 2.91), Vec3(1.45, 3.86, 0.12)};
  const auto area = [](const std::vector<Vec3>& p) {
    Vec3 sum = Vec3::Zero();
    for (std::size_t i = 1; i + 1 < p.size(); ++i) sum += (p[i] - p[0]).cross(p[i + 1] - p[0]);
    return 0.5 * sum.norm();
  };
  double pieces_area = 0, worst_outside = 0, vertex_max = -1e30, worst_weights = 0;
  int pieces = 0;
  for_each_kuhn_piece(t, [&](const std::array<std::array<int, 3>, 4>& c, const std::vector<Vec3>& polygon) {
    ++pieces;
    pieces_area += area(polygon);
    // Every vertex in the tetrahedron: barycentric coordinates from the corners, all at least 0.
    Eigen::Matrix3d m;
    const Vec3 c0(c[0][0], c[0][1], c[0][2]);
    for (int k = 0; k < 3; ++k) m.col(k) = Vec3(c[k + 1][0], c[k + 1][1], c[k + 1][2]) - c0;
    for (const Vec3& x : polygon) {
      const Vec3 b = m.inverse() * (x - c0);
      worst_outside = std::max({worst_outside, -b.minCoeff(), b.sum() - 1.0});
      vertex_max = std::max(vertex_max, kuhn_interpolate(noise, x));
      // kuhn_barycentric gives the interpolant's weights of the corners at x.
      const std::array<double, 4> lambda = kuhn_barycentric(c, x);
      double weighted = 0;
      for (int k = 0; k < 4; ++k) weighted += lambda[k] * noise(c[k][0], c[k][1], c[k][2]);
      worst_weights = std::max(worst_weights, std::abs(weighted - kuhn_interpolate(noise, x)));
    }
  });
  // Analytic: the same linear function on the tetrahedron; 1e-6 is float round-off of the samples.
  CHECK(worst_weights < 1e-6);
  CHECK(pieces > 20);
  // Analytic: the pieces tile the triangle (area to round-off) and lie in their tetrahedra.
  CHECK(pieces_area == Approx(area({t[0], t[1], t[2]})).epsilon(1e-12));
  CHECK(worst_outside < 1e-12);
  // The interpolant of grid-scale noise is linear on each piece, so no point of the triangle exceeds the
  // largest value at the pieces' vertices.
  double sampled_max = -1e30;
  for (int i = 0; i <= 200; ++i)
    for (int j = 0; i + j <= 200; ++j) {
      const Vec3 x = t[0] + (i / 200.0) * (t[1] - t[0]) + (j / 200.0) * (t[2] - t[0]);
      sampled_max = std::max(sampled_max, kuhn_interpolate(noise, x));
    }
  CHECK(sampled_max <= vertex_max + 1e-6);
  CHECK(sampled_max > vertex_max - 0.1);  // the samples (0.03 apart) come close to it
}

namespace {

// The extracted surface of a lattice field given by its dry (inside, -1) and wet (+1) points.
struct Topology {
  int components, genus;
  bool operator==(const Topology& o) const { return components == o.components && genus == o.genus; }
};
// Whether lattice point (i, j, k) of the n^3 block `inside` is dry; the points around the block are wet.
bool inside_at(const std::vector<char>& inside, int n, int i, int j, int k) {
  return i >= 0 && j >= 0 && k >= 0 && i < n && j < n && k < n && inside[(k * n + j) * n + i];
}

Topology topology_of(const std::vector<char>& inside, int n) {
  const auto f = [&](int i, int j, int k) { return inside_at(inside, n, i, j, k) ? -1.f : 1.f; };
  const SurfaceMesh m = marching_tetrahedra(box_cubes(-1, n), f, 1.0);
  return {connected_components(m), genus(m)};
}

std::uint16_t link_mask(const std::vector<char>& inside, int n, int i, int j, int k, bool want_inside) {
  std::uint16_t mask = 0;
  for (int b = 0; b < 14; ++b) {
    const auto d = kuhn_neighbour(b);
    if (inside_at(inside, n, i + d[0], j + d[1], k + d[2]) == want_inside) mask |= std::uint16_t(1u << b);
  }
  return mask;
}

}  // namespace

TEST_CASE("marching tetrahedra: the Kuhn link of a point tells which flips keep or raise the genus",
          "[levelset]") {
  // Analytic: the link is a triangulated sphere of 14 vertices and 36 edges.
  int edges = 0;
  for (int a = 0; a < 14; ++a)
    for (int b = a + 1; b < 14; ++b) edges += kuhn_link_components(std::uint16_t((1u << a) | (1u << b))) == 1;
  CHECK(edges == 36);
  CHECK(kuhn_link_components(0) == 0);
  CHECK(kuhn_link_components(0x3FFF) == 1);
  // A sheet one point thick (the plane z = 0) has wet neighbours above and below: two pieces, and flipping
  // its middle point opens a hole, genus 0 to 1.
  const int n = 7;
  std::vector<char> sheet(n * n * n, 0);
  for (int j = 1; j < n - 1; ++j)
    for (int i = 1; i < n - 1; ++i) sheet[(3 * n + j) * n + i] = 1;
  CHECK(kuhn_link_components(link_mask(sheet, n, 3, 3, 3, false)) == 2);
  const Topology plate = topology_of(sheet, n);
  sheet[(3 * n + 3) * n + 3] = 0;
  const Topology holed = topology_of(sheet, n);
  CHECK(plate == Topology{1, 0});
  CHECK(holed == Topology{1, 1});
  // Random fields, random dry points flipped wet: with the wet neighbours in one piece the genus never
  // rises, and with the dry ones in one piece too the topology stays (the flip is simple).
  std::uint32_t seed = 12345;
  const auto next = [&] { return (seed = seed * 1664525u + 1013904223u) >> 8; };
  int simple = 0, cuts = 0, raising = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<char> inside(n * n * n);
    for (char& c : inside) c = next() % 100 < 60;
    const int i = 1 + next() % (n - 2), j = 1 + next() % (n - 2), k = 1 + next() % (n - 2);
    inside[(k * n + j) * n + i] = 1;
    const int wet = kuhn_link_components(link_mask(inside, n, i, j, k, false));
    const int dry = kuhn_link_components(link_mask(inside, n, i, j, k, true));
    const Topology before = topology_of(inside, n);
    inside[(k * n + j) * n + i] = 0;
    const Topology after = topology_of(inside, n);
    if (wet == 1) {
      CHECK(after.genus <= before.genus);
      if (dry == 1) {
        CHECK(after == before);
        ++simple;
      } else {
        ++cuts;
      }
    } else if (after.genus > before.genus) {
      ++raising;
    }
  }
  // The random fields exercise every case.
  CHECK(simple > 50);
  CHECK(cuts > 10);
  CHECK(raising > 10);
}
