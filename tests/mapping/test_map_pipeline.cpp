// End to end on real flow leaves (slow): the default shape and a second pose made in code, foliated by the FEM
// backend, projected to the input's triangulation and mapped.
#include <catch2/catch.hpp>
#include <random>

#include "foliate/mapping/deformation.hpp"
#include "foliate/mapping/volume_map.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/metrics/nesting.hpp"
#include "foliate/pipeline/foliation.hpp"

using namespace foliate;

TEST_CASE("map between two poses of the default shape through FEM leaves", "[mapping][slow]") {
  const SurfaceMesh a = make_default_shape(4);
  const SurfaceMesh b = smooth_deformation(a, 0.3);
  FoliationOptions o = every_step_leaves({});  // as foliate map does (docs/mapping.md, Command)
  o.flow.max_steps = 12;
  Interrupter none;
  const Foliation fa = foliate_mesh(a, o, none);
  const Foliation fb = foliate_mesh(b, o, none);
  SameTriangulationOptions so;
  so.fit_samples = 5000;
  auto project = [&](const Foliation& f) {
    std::vector<SurfaceMesh> leaves;
    for (const Leaf& l : f.leaves) leaves.push_back(l.mesh);
    return project_same_triangulation(f.input, leaves, f.injection_point, so);
  };
  const SameTriangulation sta = project(fa), stb = project(fb);
  for (const SameTriangulation* st : {&sta, &stb}) {
    for (size_t k = 0; k < st->leaves.size(); ++k) {
      INFO("leaf " << k);
      REQUIRE(st->leaves[k].faces == a.faces);
      // 0.01 of the diagonal: this test's own bound (docs/mapping.md measures 0.038 on hand.off, not this shape).
      REQUIRE(st->fit[k].max_distance < 0.01);
      REQUIRE(st->fit[k].flipped == 0);
    }
    REQUIRE(st->nesting_violations == 0);
  }
  const VolumeMap map = make_volume_map(sta, fa.injection_point, stb, fb.injection_point, 6);
  REQUIRE(nesting_violations(map.a.leaves()) == 0);
  REQUIRE(nesting_violations(map.b.leaves()) == 0);
  const double diag = bounding_box(b).diagonal();
  for (int k = 0; k < map.a.leaf_count(); ++k) {
    const MapResult r = map_points(map.a, map.b, map.a.leaves()[k].vertices);
    for (size_t v = 0; v < r.points.size(); ++v) {
      INFO("leaf " << k << ", vertex " << v);
      REQUIRE(r.undefined_reason[v].empty());
      // Round-off: a vertex of leaf k maps to the same vertex of B's leaf k.
      REQUIRE((r.points[v] - map.b.leaves()[k].vertices[v]).norm() < 1e-9 * diag);
    }
  }
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0, 1);
  const BoundingBox box = bounding_box(a);
  std::vector<Vec3> points;
  while (points.size() < 1000) {
    const Vec3 p = box.min + (box.max - box.min).cwiseProduct(Vec3(u(rng), u(rng), u(rng)));
    if (map.a.inside(p)) points.push_back(p);
  }
  const MapResult r = map_points(map.a, map.b, points);
  int undefined = 0;
  for (const auto& [reason, count] : r.undefined) undefined += count;
  REQUIRE(undefined == 0);
  REQUIRE(r.outside_target == 0);
}
