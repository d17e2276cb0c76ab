#include <catch2/catch.hpp>
#include <cmath>

#include "foliate/core/errors.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/remesh/remesh.hpp"
#include "test_support.hpp"

using namespace foliate;

TEST_CASE("remeshing a sphere reaches the target edge length and keeps the shape", "[remesh]") {
  const SurfaceMesh sphere = make_sphere(1.0, 3);
  RemeshOptions o;
  o.target_edge_length = 0.05;
  const SurfaceMesh out = isotropic_remesh(sphere, o);
  // 0.2: this test's own bound on CGAL's isotropic remeshing (its edges lie in [4/5, 4/3] of the target).
  CHECK(mean_edge_length(out) == Approx(o.target_edge_length).epsilon(0.2));
  CHECK(genus(out) == 0);
  CHECK(connected_components(out) == 1);
  // Orientation is kept (positive volume) and the volume is that of the input polyhedron up to the chords.
  // Analytic: the output lies on the subdivision-3 input, whose volume is 0.86 % below the ball's and whose faces are
  // within 4.5e-3 of radius 1.
  CHECK(enclosed_volume(out) == Approx(enclosed_volume(sphere)).epsilon(0.01));
  for (const Vec3& v : out.vertices) CHECK(v.norm() == Approx(1.0).epsilon(0.01));
}

TEST_CASE("remeshing refuses bad input and bad options", "[remesh]") {
  SurfaceMesh sphere = make_sphere(1.0, 2);
  RemeshOptions o;
  CHECK_THROWS_AS(isotropic_remesh(sphere, o), UsageError);  // no target set
  o.target_edge_length = 1e-5;
  CHECK_THROWS_AS(isotropic_remesh(sphere, o), UsageError);  // would make ~1e11 faces
  o.target_edge_length = 0.1;
  SurfaceMesh open = sphere;
  open.faces.pop_back();
  CHECK_THROWS_AS(isotropic_remesh(open, o), InvalidInput);
  SurfaceMesh nan = sphere;
  nan.vertices[0].x() = std::nan("");
  CHECK_THROWS_AS(isotropic_remesh(nan, o), InvalidInput);
}

TEST_CASE("remeshing answers an interrupt within a second", "[remesh][interrupt][resources]") {
  // CGAL's isotropic remeshing takes no visitor; it polls through the vertex point map every 4096 point reads.
  const SurfaceMesh sphere = make_sphere(1.0, 5);
  RemeshOptions o;
  o.target_edge_length = 0.02;
  test::check_answers_interrupts(
      [&](Interrupter& i) {
        o.interrupter = &i;
        isotropic_remesh(sphere, o);
      },
      100);
}

TEST_CASE("the smooth lift puts a remeshed sphere back on the sphere", "[remesh]") {
  // The subdivision-2 sphere's vertices lie on the unit sphere, its flat faces up to 0.018 inside it.
  const SurfaceMesh sphere = make_sphere(1.0, 2);
  RemeshOptions o;
  o.target_edge_length = 0.1;
  const SurfaceMesh flat = isotropic_remesh(sphere, o);
  o.smooth = true;
  const SurfaceMesh lifted = isotropic_remesh(sphere, o);
  double flat_gap = 0, lifted_gap = 0;
  for (const Vec3& v : flat.vertices) flat_gap = std::max(flat_gap, std::abs(v.norm() - 1.0));
  for (const Vec3& v : lifted.vertices) lifted_gap = std::max(lifted_gap, std::abs(v.norm() - 1.0));
  INFO("largest distance to the sphere: flat " << flat_gap << ", lifted " << lifted_gap);
  CHECK(flat_gap > 0.005);
  // Third order in the input's edge (0.3): the lift's error is a small part of the chords' sagitta.
  CHECK(lifted_gap < 0.1 * flat_gap);
  CHECK(genus(lifted) == 0);
  // Inscribed in the sphere, the flat result loses volume; lifted, it has the inscribed polyhedron's volume
  // at its own finer resolution, closer to the ball's.
  const double ball = 4.0 * M_PI / 3.0;
  INFO("volumes: ball " << ball << ", input " << enclosed_volume(sphere) << ", flat " << enclosed_volume(flat)
                        << ", lifted " << enclosed_volume(lifted));
  CHECK(std::abs(enclosed_volume(lifted) - ball) < 0.25 * std::abs(enclosed_volume(flat) - ball));
  o.feature_angle_deg = 60;
  CHECK_THROWS_AS(isotropic_remesh(sphere, o), UsageError);
}
