#include <catch2/catch.hpp>
#include <algorithm>

#include "foliate/core/errors.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/metrics/distance.hpp"
#include "foliate/metrics/nesting.hpp"
#include "test_support.hpp"

using namespace foliate;

TEST_CASE("concentric spheres are nested, crossing and outside ones are not", "[metrics]") {
  const SurfaceMesh outer = make_sphere(1.0, 3);
  REQUIRE(is_nested(outer, make_sphere(0.8, 3, Vec3(0.1, 0, 0))));
  // Crosses the outer surface.
  const NestingCheck crossing = check_nesting(outer, make_sphere(0.5, 3, Vec3(0.7, 0, 0)));
  REQUIRE(crossing.surfaces_intersect);
  REQUIRE_FALSE(crossing.nested());
  // Its farthest point is 0.7 + 0.5 from the centre, 0.2 outside (up to the polygonal approximation).
  REQUIRE(crossing.outside_samples > 0);
  // Analytic: up to the subdivision-3 polygons' sagitta (4.5e-3 r).
  REQUIRE(crossing.outside_depth == Approx(0.2).margin(0.01));
  // Disjoint and outside: no intersection, but not inside.
  const NestingCheck outside = check_nesting(outer, make_sphere(0.2, 3, Vec3(3, 0, 0)));
  REQUIRE_FALSE(outside.surfaces_intersect);
  REQUIRE_FALSE(outside.inner_inside);
  // Analytic: its farthest point, 3.2 from the centre, is 2.2 outside, up to the polygons' sagitta (4.5e-3 r).
  REQUIRE(outside.outside_depth == Approx(2.2).margin(0.01));
  const NestingCheck inside = check_nesting(outer, make_sphere(0.8, 3, Vec3(0.1, 0, 0)));
  REQUIRE(inside.outside_samples == 0);
  REQUIRE(inside.outside_depth == 0.0);
  // The outer one inside the inner one: swapped order.
  REQUIRE_FALSE(is_nested(make_sphere(0.5, 3), outer));
  REQUIRE(nesting_violations({outer, make_sphere(0.8, 3), make_sphere(0.5, 3), make_sphere(0.6, 3)}) == 1);
}

TEST_CASE("distances between spheres match the analytic values", "[metrics]") {
  // Concentric spheres: every point is |r1 - r2| away (up to the polygonal approximation).
  const SurfaceDistance d = surface_distance(make_sphere(1.0, 5), make_sphere(0.8, 5));
  // Analytic: the subdivision-5 polygons' sagitta (3e-4) and the sampling of the distance.
  REQUIRE(d.hausdorff == Approx(0.2).epsilon(0.02));
  REQUIRE(d.mean == Approx(0.2).epsilon(0.02));
  // Shifted equal spheres: Hausdorff = shift, mean < shift.
  const SurfaceDistance s = surface_distance(make_sphere(1.0, 5), make_sphere(1.0, 5, Vec3(0.1, 0, 0)));
  // Analytic: as above, plus the samples' spacing along the shift.
  REQUIRE(s.hausdorff == Approx(0.1).epsilon(0.03));
  REQUIRE(s.mean < 0.8 * s.hausdorff);
  REQUIRE(surface_distance(make_sphere(1.0, 3), make_sphere(1.0, 3)).hausdorff < 1e-12);
}

TEST_CASE("a distance asked to stop throws Interrupted", "[metrics]") {
  FlagInterrupter flag;
  DistanceOptions o;
  o.interrupter = &flag;
  CHECK(surface_distance(make_sphere(1.0, 3), make_sphere(0.8, 3), o).hausdorff == Approx(0.2).epsilon(0.05));
  flag.request();
  CHECK_THROWS_AS(surface_distance(make_sphere(1.0, 5), make_sphere(0.8, 5), o), Interrupted);
}

TEST_CASE("nesting defects: a spike of the outer surface through an inner face", "[metrics]") {
  // The outer cube's top is an inward pyramid down to z = 0.5; the inner cube's flat top at z = 0.8 has no
  // vertex above the spike, so every inner vertex is inside and only the two top triangles cross.
  const SurfaceMesh outer = test::make_cube(1.0, true, 0.5);
  const SurfaceMesh inner = test::make_cube(0.8);
  const NestingCheck d = check_nesting(outer, inner, {0, true});
  REQUIRE(d.outside_vertices.empty());
  REQUIRE(d.crossing_faces.size() == 2);
  for (int f : d.crossing_faces) REQUIRE(inner.vertices[inner.faces[f][0]].z() == 0.8);
  REQUIRE_FALSE(check_nesting(outer, inner).nested());
  // Without the dent the inner cube is strictly inside.
  REQUIRE(check_nesting(test::make_cube(1.0, true), inner, {0, true}).outside_vertices.empty());
  REQUIRE(check_nesting(test::make_cube(1.0, true), inner).nested());
}

TEST_CASE("nesting defects: zero-area triangles are tested as the segments they are", "[metrics]") {
  // Projected same-triangulation leaves have zero-area triangles where vertices snapped together; CGAL's
  // triangle-triangle test does not accept them. Vertex 5 of the inner cube moves onto the diagonal 4-7 of
  // its top, so top triangle 2 = (4, 5, 7) is a segment from (-0.8, -0.8, 0.8) to (0.8, 0.8, 0.8).
  SurfaceMesh inner = test::make_cube(0.8);
  REQUIRE(inner.faces[2] == Face{4, 5, 7});
  inner.vertices[5] = 0.5 * (inner.vertices[4] + inner.vertices[7]);
  // The dent's pyramid is 0.6 wide at z = 0.8: the segment crosses its sides.
  const NestingCheck d = check_nesting(test::make_cube(1.0, true, 0.5), inner, {0, true});
  REQUIRE(std::count(d.crossing_faces.begin(), d.crossing_faces.end(), 2) == 1);
  REQUIRE_FALSE(check_nesting(test::make_cube(1.0, true, 0.5), inner).nested());
  // Without the dent the segment, like the rest of the inner cube, is strictly inside.
  REQUIRE(check_nesting(test::make_cube(1.0, true), inner, {0, true}).outside_vertices.empty());
  REQUIRE(check_nesting(test::make_cube(1.0, true), inner).nested());
}
