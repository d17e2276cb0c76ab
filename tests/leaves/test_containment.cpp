#include <catch2/catch.hpp>

#include "foliate/core/errors.hpp"
#include "foliate/leaves/containment.hpp"
#include "foliate/mesh/detail/self_intersections.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/metrics/nesting.hpp"
#include "test_support.hpp"

using namespace foliate;
using test::rotated;

TEST_CASE("containment clips a leaf that pokes out of its predecessor to its inside", "[leaves]") {
  // The unit sphere, then an ellipsoid that pokes 2 % out of it along x and lies inside elsewhere.
  std::vector<SurfaceMesh> leaves = {make_sphere(1.0, 3), rotated(make_ellipsoid({1.02, 0.9, 0.9}, 3), 0.3)};
  REQUIRE_FALSE(is_nested(leaves[0], leaves[1]));
  const SurfaceMesh input = leaves[0];
  Interrupter never;
  const std::vector<LeafContainment> r = contain_leaves(leaves, {}, never);
  REQUIRE(r.size() == 2);
  CHECK(r[1].cuts == 1);
  CHECK(r[1].failure.empty());
  CHECK(is_nested(leaves[0], leaves[1]));
  CHECK(genus(leaves[1]) == 0);
  CHECK(leaves[0].vertices == input.vertices);  // leaf 0 is never changed
  // The clipped part is the cap beyond the sphere: at most the 0.02 it poked out (plus the chords of the
  // sphere and the gap), relative to the diagonal 2 sqrt 3.
  const double diag = bounding_box(input).diagonal();
  CHECK(r[1].distance > 0.005 / diag);
  CHECK(r[1].distance < 0.03 / diag);
  // Only the cap went: the volume is the ellipsoid's, less a little.
  const double ellipsoid = 4.0 / 3.0 * M_PI * 1.02 * 0.9 * 0.9;
  CHECK(enclosed_volume(leaves[1]) < ellipsoid);
  // Analytic: the cap beyond the sphere (0.02 deep) holds well under 1 % of the ellipsoid, plus the polygon's 0.86 % (3
  // subdivisions).
  CHECK(enclosed_volume(leaves[1]) > 0.98 * ellipsoid);
  // The clip is leaf 0's inward offset by `gap` (1e-4 of its diagonal, docs/fem.md): leaf 1 lies inside the
  // offset by 0.9 gap and reaches past the one by 1.1 gap (the cut lies on the 1.0 offset).
  const auto offset = [&](double depth) {
    std::vector<char> fold;
    const std::vector<Vec3> dir = offset_directions(input, fold);
    SurfaceMesh m = input;
    for (std::size_t v = 0; v < m.vertices.size(); ++v) m.vertices[v] -= depth * diag * dir[v];
    return m;
  };
  const double gap = ContainmentOptions{}.gap;
  CHECK(is_nested(offset(0.9 * gap), leaves[1]));
  CHECK_FALSE(is_nested(offset(1.1 * gap), leaves[1]));
}

TEST_CASE("containment nests a chain strictly and leaves nested leaves alone", "[leaves]") {
  // Three spheres shrinking by less than the chords of their different triangulations (4e-3 against a
  // sagitta of about 1e-2 at 3 subdivisions): consecutive leaves cross although the spheres nest.
  std::vector<SurfaceMesh> leaves = {make_sphere(1.0, 3), rotated(make_sphere(0.996, 3), 0.2),
                                     rotated(make_sphere(0.992, 3), 0.4), make_sphere(0.5, 2)};
  REQUIRE(nesting_violations(leaves) >= 2);
  const SurfaceMesh last = leaves[3];
  Interrupter never;
  const std::vector<LeafContainment> r = contain_leaves(leaves, {}, never);
  CHECK(nesting_violations(leaves) == 0);
  CHECK(r[1].cuts >= 1);
  CHECK(r[2].cuts >= 1);
  CHECK(r[3].cuts == 0);  // already well inside
  CHECK(leaves[3].vertices == last.vertices);
  for (int k = 1; k < 3; ++k) {
    CHECK(r[k].failure.empty());
    // Analytic: a cut moves a leaf by about the chords' sagitta (4.5e-3 at 3 subdivisions) plus the shrink 4e-3:
    // 0.0025 of the diagonal 2 sqrt 3; measured 2.3e-4 (2473d2f); 0.02 is slack.
    CHECK(r[k].distance < 0.02);
  }
}

TEST_CASE("containment keeps a self-intersecting leaf and says why", "[leaves]") {
  // Two overlapping spheres in one mesh: it intersects itself, so no Boolean operation applies.
  SurfaceMesh twin = make_sphere(0.6, 2, Vec3(0.3, 0, 0));
  const SurfaceMesh other = make_sphere(0.6, 2, Vec3(-0.3, 0, 0));
  const int base = int(twin.vertices.size());
  twin.vertices.insert(twin.vertices.end(), other.vertices.begin(), other.vertices.end());
  for (Face f : other.faces) twin.faces.push_back({f[0] + base, f[1] + base, f[2] + base});
  std::vector<SurfaceMesh> leaves = {make_sphere(0.8, 3), twin};
  const SurfaceMesh before = leaves[1];
  Interrupter never;
  const std::vector<LeafContainment> r = contain_leaves(leaves, {}, never);
  CHECK(r[1].cuts == 0);
  CHECK(r[1].failure.find("intersects itself") != std::string::npos);
  CHECK(leaves[1].vertices == before.vertices);

  ContainmentOptions bad;
  bad.gap = 0;
  CHECK_THROWS_AS(contain_leaves(leaves, bad, never), UsageError);
}

TEST_CASE("containment smooths a local fold away before clipping", "[leaves]") {
  // The poking ellipsoid of the first case, with a vertex moved past one of its neighbours: its faces fold
  // over the neighbour's. (A leaf that nests is left alone, folds and all: nesting is what this stage does.)
  // (Rotated like the first case: unrotated, the cut passes exactly through vertices of both meshes and
  // leaves zero-area triangles, which a self-intersection test reports.)
  SurfaceMesh inner = rotated(make_ellipsoid({1.02, 0.9, 0.9}, 3), 0.3);
  const std::vector<std::vector<int>> ring = vertex_neighbours(inner);
  const int v = 0, w = ring[0][0];
  inner.vertices[v] = inner.vertices[w] + 0.6 * (inner.vertices[w] - inner.vertices[v]);
  REQUIRE(detail::find_self_intersections(inner).pairs > 0);
  std::vector<SurfaceMesh> leaves = {make_sphere(1.0, 3), inner};
  Interrupter never;
  const std::vector<LeafContainment> r = contain_leaves(leaves, {}, never);
  CHECK(r[1].unfolded);
  CHECK(r[1].cuts == 1);
  CHECK(r[1].failure.empty());
  CHECK(detail::find_self_intersections(leaves[1]).pairs == 0);
  CHECK(is_nested(leaves[0], leaves[1]));
  // Only the cap and the fold's neighbourhood moved: by about the fold's size (one edge of 0.1), not more.
  CHECK(r[1].distance > 0);
  CHECK(r[1].distance < 0.2 / bounding_box(leaves[0]).diagonal());
}

TEST_CASE("containment replaces a leaf whose thin part crossed itself by the region it encloses", "[leaves]") {
  // A thin fin whose two sides passed through each other towards its tip, as dino.off's limbs do in the FEM's
  // leaves 1 and 2: the width is scaled by 1 - 3 t (t from 0 at x = 0.6 to 1 at the tip x = 1), so it
  // changes sign at x = 0.6 + 0.4 / 3 and the tip beyond is inside-out (enclosed -1 times). The smoothing
  // cannot remove that; the enclosed region is the fin cut at the crossing. Leaf 0 is cut by the fin's other
  // end, so the leaf needs clipping.
  SurfaceMesh fin = make_ellipsoid({1.0, 0.15, 0.3}, 4);
  for (Vec3& p : fin.vertices) p.y() *= 1 - 3 * std::clamp((p.x() - 0.6) / 0.4, 0.0, 1.0);
  REQUIRE(detail::find_self_intersections(fin).pairs > 0);
  const std::vector<SurfaceMesh> given = {make_sphere(0.95, 4), fin};
  Interrupter never;

  std::vector<SurfaceMesh> leaves = given;
  ContainmentOptions o;
  o.untangle_volume_tolerance = 0.05;  // the inside-out tip holds 3.4 % of the fin's volume
  const std::vector<LeafContainment> r = contain_leaves(leaves, o, never);
  CHECK(r[1].untangled);
  CHECK(r[1].cuts == 1);
  CHECK(r[1].failure.empty());
  CHECK(detail::find_self_intersections(leaves[1]).pairs == 0);
  CHECK(is_nested(leaves[0], leaves[1]));
  CHECK(genus(leaves[1]) == 0);
  CHECK(connected_components(leaves[1]) == 1);
  double tip = -1;
  for (const Vec3& p : leaves[1].vertices) tip = std::max(tip, p.x());
  // Analytic: the crossing is at x = 0.6 + 0.4 / 3; 0.02, a quarter of the subdivision-4 fin's largest edge (0.08), is
  // this test's own bound.
  CHECK(tip == Approx(0.6 + 0.4 / 3).margin(0.02));  // cut where the sides cross
  // The cut leaves a crease whose vertices have no inward offset direction; flattening it leaves fewer.
  const auto folds = [](const SurfaceMesh& m) {
    std::vector<char> fold;
    offset_directions(m, fold);
    return std::count(fold.begin(), fold.end(), 1);
  };
  std::vector<SurfaceMesh> creased = given;
  ContainmentOptions keep = o;
  keep.flatten_untangled = false;
  REQUIRE(contain_leaves(creased, keep, never)[1].untangled);
  INFO("fold vertices: " << folds(leaves[1]) << " flattened, " << folds(creased[1]) << " not");
  CHECK(folds(creased[1]) > 0);
  CHECK(folds(leaves[1]) < folds(creased[1]));
  CHECK(r[1].distance > 0.1 / bounding_box(given[0]).diagonal());  // the lost tip is reported

  // The region's volume differs from the leaf's signed volume by the tip's: beyond the tolerance the leaf is
  // kept as it is.
  leaves = given;
  o.untangle_volume_tolerance = 0.01;
  const std::vector<LeafContainment> strict = contain_leaves(leaves, o, never);
  CHECK_FALSE(strict[1].untangled);
  CHECK(strict[1].failure.find("intersects itself") != std::string::npos);
  CHECK(leaves[1].vertices == fin.vertices);
}

TEST_CASE("containment answers an interrupt within a second in its nesting checks and its clip",
          "[leaves][interrupt][resources]") {
  // Two crossing spheres of 82k faces each: the nesting checks and the clip's corefinement take seconds, and
  // CGAL's corefinement polls nothing but the visitor's progress callbacks.
  const std::vector<SurfaceMesh> input = {make_sphere(1.0, 6), make_sphere(1.0, 6, Vec3(0.05, 0, 0))};
  test::check_answers_interrupts(
      [&](Interrupter& interrupter) {
        std::vector<SurfaceMesh> leaves = input;
        contain_leaves(leaves, {}, interrupter);
      },
      100);
}
