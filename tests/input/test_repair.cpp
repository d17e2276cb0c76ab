// --repair on shapes built here: holes, intersecting parts, several components, a sheet that bounds nothing.
#include <catch2/catch.hpp>
#include <array>
#include <cmath>
#include <map>

#include "foliate/core/errors.hpp"
#include "foliate/input/mesh_repair.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/metrics/distance.hpp"
#include "test_support.hpp"

using namespace foliate;

namespace {

/// The box [lo, hi] with every side split into n x n squares of two triangles, outward, vertices shared.
SurfaceMesh make_box(const Vec3& lo, const Vec3& hi, int n) {
  SurfaceMesh m;
  std::map<std::array<int, 3>, int> index;  // grid coordinates 0..n per axis
  auto vertex = [&](std::array<int, 3> g) {
    const auto [it, inserted] = index.emplace(g, int(m.vertices.size()));
    if (inserted) {
      Vec3 p;
      for (int k = 0; k < 3; ++k) p[k] = lo[k] + (hi[k] - lo[k]) * g[k] / n;
      m.vertices.push_back(p);
    }
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;  // e_u x e_v = e_axis
    for (int side = 0; side < 2; ++side) {
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          std::array<int, 4> q;
          const int corner[4][2] = {{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}};
          for (int c = 0; c < 4; ++c) {
            std::array<int, 3> g;
            g[axis] = side * n;
            g[u] = corner[c][0];
            g[v] = corner[c][1];
            q[c] = vertex(g);
          }
          if (side == 1) {
            m.faces.push_back({q[0], q[1], q[2]});
            m.faces.push_back({q[0], q[2], q[3]});
          } else {
            m.faces.push_back({q[0], q[2], q[1]});
            m.faces.push_back({q[0], q[3], q[2]});
          }
        }
      }
    }
  }
  return m;
}

SurfaceMesh combine(SurfaceMesh a, const SurfaceMesh& b) {
  const int offset = int(a.vertices.size());
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (Face f : b.faces) a.faces.push_back({f[0] + offset, f[1] + offset, f[2] + offset});
  return a;
}

/// Removes the faces whose centroid lies within `radius` of `centre`.
SurfaceMesh punch(SurfaceMesh m, const Vec3& centre, double radius) {
  std::vector<Face> kept;
  for (const Face& f : m.faces) {
    const Vec3 c = (m.vertices[f[0]] + m.vertices[f[1]] + m.vertices[f[2]]) / 3.0;
    if ((c - centre).norm() > radius) kept.push_back(f);
  }
  m.faces = kept;
  return m;
}

RepairOptions repair_on() {
  RepairOptions o;
  o.enabled = true;
  return o;
}

/// validate_or_repair's message for a mesh it rejects.
std::string rejection(SurfaceMesh m, const RepairOptions& repair) {
  Interrupter none;
  try {
    validate_or_repair(m, {}, repair, none);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

/// The properties every repaired mesh must have, checked independently of validate(): closed, manifold,
/// no self-intersection (validate() again, on a copy, finds nothing left to change).
void require_valid(const SurfaceMesh& m) {
  SurfaceMesh copy = m;
  const ValidationReport again = validate(copy);
  CHECK(again.repairs.empty());
  CHECK(again.components == 1);
  CHECK(again.self_intersections_checked);
}

}  // namespace

TEST_CASE("a cube with two faces removed is rejected with a pointer to --repair, and repaired by hole filling",
          "[input][repair]") {
  const SurfaceMesh cube = make_box(Vec3(-1, -1, -1), Vec3(1, 1, 1), 4);
  SurfaceMesh open = cube;
  open.faces.erase(open.faces.begin(), open.faces.begin() + 2);  // one square of the -x side: 4 boundary edges

  const std::string message = rejection(open, {});
  INFO(message);
  CHECK(message.find("not closed: 4 boundary edges") != std::string::npos);
  CHECK(message.find("--repair") != std::string::npos);

  SurfaceMesh m = open;
  Interrupter none;
  const ValidationReport r = validate_or_repair(m, {}, repair_on(), none);
  require_valid(m);
  CHECK(r.repair.method == std::vector<std::string>{"fill_holes"});
  CHECK(r.repair.holes_filled == 1);
  CHECK(r.repair.boundary_edges_before == 4);
  CHECK(r.repair.faces_before == int(open.faces.size()));
  CHECK(r.repair.faces_after >= int(cube.faces.size()));
  // A planar square hole is filled in its plane: the cube's volume 8 and its surface come back.
  CHECK(r.volume == Approx(8.0).epsilon(1e-9));
  CHECK(surface_distance(m, cube).hausdorff < 1e-9);
  // Measured against the open input, the patch's centre lies half a square's side (0.25) from the hole's rim:
  // 0.25 / (2 sqrt 3) = 0.0722 of the diagonal, which the sampling approaches from below.
  CHECK(r.repair.hausdorff <= 0.25 / (2 * std::sqrt(3.0)) + 1e-12);
  CHECK(r.repair.hausdorff > 0.95 * 0.25 / (2 * std::sqrt(3.0)));
  CHECK(r.repairs.front().find("--repair (fill_holes)") == 0);
}

TEST_CASE("a sphere with two small holes is filled close to the sphere", "[input][repair]") {
  const SurfaceMesh sphere = make_sphere(1.0, 4);
  const SurfaceMesh open = punch(punch(sphere, Vec3(0, 0, 1), 0.15), Vec3(1, 0, 0), 0.1);
  SurfaceMesh m = open;
  Interrupter none;
  const ValidationReport r = validate_or_repair(m, {}, repair_on(), none);
  require_valid(m);
  CHECK(r.repair.holes_filled == 2);
  CHECK(r.repair.boundary_edges_before > 6);
  // The faired patches follow the sphere: the volume is the icosphere's within 0.1 % and the surface lies within
  // a thousandth of the diagonal of the whole icosphere. From the open input, the patches' centres are up to a
  // hole's radius away (0.15, plus the rim's jag: at most 0.2 / 2 = 0.1 of the diagonal 2).
  CHECK(r.volume == Approx(enclosed_volume(sphere)).epsilon(1e-3));
  CHECK(surface_distance(m, sphere).hausdorff < 5e-3);
  const double diagonal = bounding_box(open).diagonal();
  CHECK(r.repair.hausdorff * diagonal > 0.08);
  CHECK(r.repair.hausdorff * diagonal < 0.2);
}

TEST_CASE("two boxes that overlap a little are autorefined into their union", "[input][repair]") {
  const SurfaceMesh a = make_box(Vec3(0, 0, 0), Vec3(1, 1, 1), 3);
  const SurfaceMesh b = make_box(Vec3(0.9, 0.2, 0.3), Vec3(1.9, 1.2, 1.3), 3);
  const SurfaceMesh both = combine(a, b);
  CHECK(rejection(both, {}).find("2 connected components") != std::string::npos);

  SurfaceMesh m = both;
  Interrupter none;
  const ValidationReport r = validate_or_repair(m, {}, repair_on(), none);
  require_valid(m);
  CHECK(r.repair.method == std::vector<std::string>{"autorefine"});
  CHECK(r.repair.intersecting_pairs_before > 0);
  CHECK(r.repair.components_before == 1);
  // Union: 1 + 1 - 0.1 * 0.8 * 0.7.
  CHECK(r.volume == Approx(2.0 - 0.056).epsilon(1e-9));
  // The union's surface lies on the input's faces; the faces it drops inside lie up to 0.36 from it.
  const double diagonal = bounding_box(both).diagonal();
  CHECK(r.repair.hausdorff * diagonal > 0.3);
  CHECK(r.repair.hausdorff * diagonal < 0.4);
}

TEST_CASE("a sphere with a patch pushed through the far side is autorefined to no self-intersections",
          "[input][repair]") {
  // The vertices near the top move down through the solid and out below the bottom: a tongue that crosses
  // the bottom of the sphere.
  SurfaceMesh dented = make_sphere(1.0, 3);
  for (Vec3& p : dented.vertices) {
    if (p.z() > 0.95) p.z() -= 2.3;
  }
  CHECK(rejection(dented, {}).find("self-intersecting") != std::string::npos);
  SurfaceMesh m = dented;
  Interrupter none;
  const ValidationReport r = validate_or_repair(m, {}, repair_on(), none);
  require_valid(m);
  CHECK(r.repair.intersecting_pairs_before > 0);
  CHECK(r.repair.method.front() == "autorefine");
  // The tongue's walls drop out and leave a tunnel: the region enclosed once. Its volume lies between the
  // input's signed volume (the tongue's part below the sphere counts negative there) and the sphere's.
  CHECK(r.genus == 1);
  CHECK(r.volume > enclosed_volume(dented));
  CHECK(r.volume < enclosed_volume(make_sphere(1.0, 3)));
}

TEST_CASE("of several disjoint solids the one with the largest volume is kept", "[input][repair]") {
  const SurfaceMesh big = make_sphere(1.0, 3);
  const SurfaceMesh two = combine(combine(make_sphere(0.3, 2, Vec3(3, 0, 0)), big), make_sphere(0.2, 2, Vec3(0, 3, 0)));
  CHECK(rejection(two, {}).find("3 connected components") != std::string::npos);
  SurfaceMesh m = two;
  Interrupter none;
  const ValidationReport r = validate_or_repair(m, {}, repair_on(), none);
  require_valid(m);
  CHECK(r.repair.method == std::vector<std::string>{"largest_component"});
  CHECK(r.repair.components_before == 3);
  CHECK(r.repair.components_dropped == 2);
  CHECK(r.volume == Approx(enclosed_volume(big)).epsilon(1e-12));
  // The dropped spheres' far sides lie 2.3 and 2.2 from the big one: the report says the repair moved that much.
  CHECK(r.repair.hausdorff * bounding_box(two).diagonal() == Approx(2.3).epsilon(0.01));
}

TEST_CASE("a hole larger than the local limit is wrapped; a sheet that bounds nothing is refused",
          "[input][repair]") {
  const SurfaceMesh cube = make_box(Vec3(-1, -1, -1), Vec3(1, 1, 1), 8);
  SurfaceMesh open = cube;
  open.faces.erase(open.faces.begin(), open.faces.begin() + 8);  // 4 squares along one edge of the -x side
  RepairOptions o = repair_on();
  o.max_hole_edges = 4;  // the hole has 10
  o.wrap_alpha = 1.0 / 20;  // closes the 0.25 x 1 slot, coarse enough to be quick
  o.wrap_offset = 1.0 / 600;
  SurfaceMesh m = open;
  Interrupter none;
  const ValidationReport r = validate_or_repair(m, {}, o, none);
  require_valid(m);
  CHECK(r.repair.method == std::vector<std::string>{"alpha_wrap"});
  CHECK(r.repair.local_failure.find("10 boundary edges") != std::string::npos);
  CHECK(r.repair.holes_filled == 0);
  const double diagonal = bounding_box(open).diagonal();
  CHECK(r.repair.offset == Approx(diagonal / 600));
  // The wrap lies outside the input by about its offset and rounds the edges at alpha's scale.
  CHECK(r.repair.hausdorff >= 0.9 / 600);
  CHECK(r.repair.hausdorff < 0.05);
  CHECK(r.volume > 8.0);
  CHECK(r.volume < 8.0 * 1.05);

  // A square sheet: the wrap is a thin slab around it, refused.
  SurfaceMesh sheet = make_box(Vec3(-1, -1, -1), Vec3(1, 1, 1), 4);
  sheet.faces.resize(32);  // the -x side only
  const std::string message = rejection(sheet, o);
  INFO(message);
  CHECK(message.find("--repair did not make it valid") != std::string::npos);
  CHECK(message.find("bounds no solid") != std::string::npos);

  // A square of two triangles closes into two coincident layers, which CGAL's autorefinement would crash on
  // (CGAL's data: in.off): the local repair stops at its zero volume, the wrap is a shell.
  SurfaceMesh square;
  square.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  square.faces = {{0, 1, 2}, {0, 2, 3}};
  const std::string flat = rejection(square, o);
  INFO(flat);
  CHECK(flat.find("local repairs: the closed surface encloses no volume") != std::string::npos);
  CHECK(flat.find("bounds no solid") != std::string::npos);
}

TEST_CASE("broken data are not repaired, and an interrupt stops the repair", "[input][repair]") {
  SurfaceMesh bad = make_sphere(1.0, 2);
  bad.faces.front()[0] = int(bad.vertices.size());  // out of range
  const std::string message = rejection(bad, repair_on());
  CHECK(message.find("out of range") != std::string::npos);
  CHECK(message.find("--repair") == std::string::npos);

  SurfaceMesh open = punch(make_sphere(1.0, 3), Vec3(0, 0, 1), 0.2);
  FlagInterrupter stop;
  stop.request();
  CHECK_THROWS_AS(validate_or_repair(open, {}, repair_on(), stop), Interrupted);

  // Inside the wrap: a hole too large to fill sends the sphere to the wrap after one poll (the local repair's
  // first), and the next poll is the wrap's own.
  test::CountingInterrupter second(2);
  RepairOptions wrap_it = repair_on();
  wrap_it.max_hole_edges = 3;
  std::string where;
  try {
    validate_or_repair(open, {}, wrap_it, second);
  } catch (const Interrupted& e) {
    where = e.what();
  }
  CHECK(where == "interrupted during repair (alpha wrap)");
  CHECK(second.polls == 2);
}
