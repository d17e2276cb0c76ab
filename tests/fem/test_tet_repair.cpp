#include <catch2/catch.hpp>
#include <cmath>

#include "foliate/core/progress.hpp"
#include "foliate/fem/detail/tet_mesh.hpp"
#include "foliate/fem/detail/tet_potential.hpp"
#include "foliate/fem/detail/tet_repair.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"

using namespace foliate;

namespace {

/// Radius of the moved boundary in direction u: the unit sphere with an l = 4 bump of amplitude a, which
/// turns convex caps of the tet boundary concave where the sphere is pushed in.
double bumped_radius(const Vec3& u, double a) {
  return 1.0 + a * (u.x() * u.x() * u.x() * u.x() + u.y() * u.y() * u.y() * u.y() + u.z() * u.z() * u.z() * u.z() - 0.6);
}

}  // namespace

TEST_CASE("tets moved with their boundary by a step's motion are repaired: none inverted, on the new boundary",
          "[fem]") {
  const SurfaceMesh sphere = make_sphere(1.0, 3);
  detail::TetMeshingParams params;
  params.edge_scale = mean_edge_length(sphere);
  params.min_radius = 1.0;  // uniform local unit on the unit sphere
  Interrupter none;
  detail::TetPotential potential(detail::LinearSolver::kEigenLdlt);
  potential.set_mesh(detail::generate_tet_mesh(sphere, params, none), "test");
  const std::vector<int> boundary = potential.boundary();
  const std::vector<Vec3> before = potential.mesh().vertices;

  // A step moves the free surface by a few edge lengths (sub-steps of max_move = 1 each, a predictor and a
  // corrector move per sub-step): the bump's radii range over 0.4 a = 3 edge lengths, and the interior follows
  // by the harmonic extension (Section 2.8), as the backend moves its tets.
  const double a = 3.0 * params.edge_scale / 0.4;
  Eigen::MatrixXd w_b(boundary.size(), 3);
  for (std::size_t k = 0; k < boundary.size(); ++k) {
    const Vec3& p = before[boundary[k]];
    w_b.row(k) = (p.normalized() * bumped_radius(p.normalized(), a) - p).transpose();
  }
  const Eigen::MatrixXd w = potential.solve_dirichlet(w_b, "test");
  detail::TetMesh moved = potential.mesh();
  for (std::size_t i = 0; i < moved.vertices.size(); ++i) moved.vertices[i] += w.row(i).transpose();
  REQUIRE(!(potential.min_volume(moved.vertices) > 0));  // the motion inverts tets: the repair has work

  std::vector<char> fixed(moved.vertices.size(), 0);
  for (int b : boundary) fixed[b] = 1;
  const std::size_t vertices_before = moved.vertices.size();
  const detail::TetRepairResult r = detail::repair_inverted_tets(moved, fixed);
  INFO("inverted " << r.inverted << " (all four vertices on the boundary: " << r.inverted_boundary << "), removed "
                   << r.peeled << ", relocated " << r.relocated);
  CHECK(r.inverted > 0);
  REQUIRE(r.repaired);
  REQUIRE(fixed.size() == moved.vertices.size());

  // No tet is inverted: the potential accepts the mesh (it throws on a non-positive volume).
  for (const auto& t : moved.tets) {
    const Vec3& p0 = moved.vertices[t[0]];
    CHECK((moved.vertices[t[1]] - p0).dot((moved.vertices[t[2]] - p0).cross(moved.vertices[t[3]] - p0)) > 0);
  }
  detail::TetPotential repaired(detail::LinearSolver::kEigenLdlt);
  REQUIRE_NOTHROW(repaired.set_mesh(moved, "test"));

  // The repaired mesh's boundary is the moved surface: its vertices are the moved boundary vertices (none moved,
  // only unused ones dropped, no interior one exposed), on the bumped sphere exactly, and its faces are chords
  // of it, within the chord error of the edge length.
  int on_boundary = 0;
  for (int b : repaired.boundary()) {
    CHECK(fixed[b]);
    const Vec3& p = moved.vertices[b];
    CHECK(std::abs(p.norm() - bumped_radius(p.normalized(), a)) < 1e-12);
    ++on_boundary;
  }
  CHECK(on_boundary + (vertices_before - moved.vertices.size()) == boundary.size());
  double volume = 0.0;
  for (const auto& t : moved.tets) {
    const Vec3& p0 = moved.vertices[t[0]];
    volume += (moved.vertices[t[1]] - p0).dot((moved.vertices[t[2]] - p0).cross(moved.vertices[t[3]] - p0)) / 6.0;
  }
  // The enclosed volume of the bumped sphere, by quadrature over a fine sphere mesh's radial cones.
  const SurfaceMesh fine = make_sphere(1.0, 6);
  double exact = 0.0;
  for (const Face& f : fine.faces) {
    Vec3 q[3];
    for (int k = 0; k < 3; ++k) q[k] = fine.vertices[f[k]].normalized() * bumped_radius(fine.vertices[f[k]].normalized(), a);
    exact += q[0].dot(q[1].cross(q[2])) / 6.0;
  }
  // The tets cover the moved domain once, up to the chords of their boundary: Mesh_3's tets of the unit ball
  // (facet distance 0.1 edge) already miss 2.6 % of it, the bump's curvature about doubles that (4.1 %).
  CHECK(std::abs(volume - exact) < 0.05 * exact);
}
