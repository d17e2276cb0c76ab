#include <catch2/catch.hpp>
#include <random>

#include "foliate/core/errors.hpp"
#include "foliate/mapping/volume_map.hpp"
#include "foliate/mesh/measures.hpp"
#include "mapping_fixtures.hpp"

using namespace foliate;

namespace {

std::vector<Vec3> random_points(const BoundingBox& box, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> p(count);
  for (Vec3& q : p) q = box.min + (box.max - box.min).cwiseProduct(Vec3(u(rng), u(rng), u(rng)));
  return p;
}

SameTriangulation foliation_of(const SurfaceMesh& input, const std::vector<SurfaceMesh>& leaves, const Vec3& c) {
  SameTriangulationOptions o;
  o.fit_samples = 0;
  return project_same_triangulation(input, leaves, c, o);
}

}  // namespace

TEST_CASE("mapping a shape to itself returns every interior point", "[mapping]") {
  const SurfaceMesh input = make_default_shape(3);
  const SameTriangulation st = foliation_of(input, test::star_leaves(input, 6, 0.15, 4), Vec3::Zero());
  const VolumeMap map = make_volume_map(st, Vec3::Zero(), st, Vec3::Zero(), 6);
  const BoundingBox box = bounding_box(input);
  const std::vector<Vec3> points = random_points(box, 3000, 11);
  const MapResult r = map_points(map.a, map.b, points);
  int inside = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!map.a.inside(points[i])) {
      REQUIRE(r.undefined_reason[i] == "outside");
      continue;
    }
    ++inside;
    REQUIRE(r.undefined_reason[i].empty());
    // Round-off: the map of a pose onto itself is the identity.
    REQUIRE((r.points[i] - points[i]).norm() < 1e-9 * box.diagonal());
    REQUIRE(r.leaf_parameter[i] >= 0.0);
    REQUIRE(r.leaf_parameter[i] <= 6.0);
  }
  REQUIRE(inside > 500);
  REQUIRE(r.undefined.count("not_covered") == 0);
  REQUIRE(r.ambiguous == 0);
  // The injection point is the apex of every cone: parameter n, mapped to itself.
  const MapResult c = map_points(map.a, map.b, {Vec3::Zero()});
  REQUIRE(c.points[0].norm() < 1e-12);
  REQUIRE(c.leaf_parameter[0] == 6.0);
}

TEST_CASE("a second pose made in code: landmarks map exactly, interior points map inside", "[mapping]") {
  const SurfaceMesh a = make_default_shape(3);
  const std::vector<SurfaceMesh> leaves_a = test::star_leaves(a, 6, 0.15, 4);
  std::vector<SurfaceMesh> leaves_b;
  for (const SurfaceMesh& m : leaves_a) leaves_b.push_back(test::deformed(m));
  const Vec3 cb = test::pose_b(Vec3::Zero());
  const SameTriangulation sta = foliation_of(a, leaves_a, Vec3::Zero());
  const SameTriangulation stb = foliation_of(leaves_b[0], leaves_b, cb);
  const VolumeMap map = make_volume_map(sta, Vec3::Zero(), stb, cb, 5);
  REQUIRE(map.a.leaf_count() == 5);
  const double diag_b = bounding_box(leaves_b[0]).diagonal();

  // Landmarks: every vertex of every matched leaf of A lands on its counterpart in B.
  for (int k = 0; k < map.a.leaf_count(); ++k) {
    const SurfaceMesh& la = map.a.leaves()[k];
    const MapResult r = map_points(map.a, map.b, la.vertices);
    for (size_t v = 0; v < la.vertices.size(); ++v) {
      INFO("leaf " << k << " vertex " << v << " " << r.undefined_reason[v]);
      REQUIRE(r.undefined_reason[v].empty());
      // Round-off: a vertex of A's leaf k maps to the same vertex of B's leaf k.
      REQUIRE((r.points[v] - map.b.leaves()[k].vertices[v]).norm() < 1e-9 * diag_b);
      // Round-off: leaf vertices map exactly (1e-9 of the diagonal), the parameter to float precision.
      REQUIRE(r.leaf_parameter[v] == Approx(double(k)).margin(1e-6));
    }
  }

  // Interior points map inside B, and near the deformation that made the pose (the two foliations differ only
  // by how the projection treats a non-linear map).
  const std::vector<Vec3> points = random_points(bounding_box(a), 2000, 5);
  const MapResult r = map_points(map.a, map.b, points);
  int inside = 0;
  double worst = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!map.a.inside(points[i])) continue;
    ++inside;
    REQUIRE(r.undefined_reason[i].empty());
    REQUIRE(map.b.inside(r.points[i]));
    worst = std::max(worst, (r.points[i] - test::pose_b(points[i])).norm() / diag_b);
  }
  REQUIRE(inside > 300);
  REQUIRE(r.outside_target == 0);
  INFO("largest distance to the generating deformation, relative to the diagonal: " << worst);
  // 0.05 of the diagonal: this test's own bound (docs/mapping.md gives no figure for this shape).
  REQUIRE(worst < 0.05);
}

TEST_CASE("a map between different connectivities is refused", "[mapping]") {
  const SurfaceMesh a = make_default_shape(3);
  const SameTriangulation sta = foliation_of(a, test::star_leaves(a, 3, 0.2, 3), Vec3::Zero());
  const SurfaceMesh b = make_sphere(0.5, 2);
  const SameTriangulation stb = foliation_of(b, {b, make_sphere(0.2, 3)}, Vec3::Zero());
  REQUIRE_THROWS_AS(make_volume_map(sta, Vec3::Zero(), stb, Vec3::Zero(), 4), InvalidInput);
  // A flow that stopped at step 0 (the input was already a sphere) leaves nothing to match.
  const SameTriangulation only_input = foliation_of(a, {a}, Vec3::Zero());
  REQUIRE_THROWS_AS(make_volume_map(only_input, Vec3::Zero(), only_input, Vec3::Zero(), 4), InvalidInput);
}
