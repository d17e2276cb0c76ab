#pragma once
// P1 finite elements on a tet mesh (paper, Sections 2.4, 2.5 and 2.8): the stiffness (cotangent) matrix split
// into interior and boundary blocks, Dirichlet solves L_II x_I = -L_IB x_B with one factorization reused
// while the connectivity stays, and tet-volume-weighted vertex gradients. Internal to the FEM backend.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "foliate/fem/detail/tet_mesh.hpp"

namespace foliate::detail {

enum class LinearSolver { kCholmodSupernodal, kEigenLdlt };

class TetPotential {
 public:
  explicit TetPotential(LinearSolver solver);
  ~TetPotential();
  TetPotential(const TetPotential&) = delete;
  TetPotential& operator=(const TetPotential&) = delete;

  /// New connectivity: finds the boundary, analyzes the sparsity pattern and factorizes. `stage` names the
  /// caller's step in error messages.
  void set_mesh(TetMesh mesh, const std::string& stage);
  /// Same connectivity, new vertex positions: reassembles the values and refactorizes (no new analysis).
  void set_positions(std::vector<Vec3> positions, const std::string& stage);

  const TetMesh& mesh() const { return mesh_; }
  /// Indices (into mesh().vertices) of the vertices on the boundary of the tet mesh.
  const std::vector<int>& boundary() const { return boundary_; }
  std::size_t interior_count() const { return interior_.size(); }

  /// Values at every vertex of the harmonic (discrete: L x = 0 on interior rows) function with the given
  /// boundary values (one column per function, rows ordered as boundary()).
  Eigen::MatrixXd solve_dirichlet(const Eigen::MatrixXd& boundary_values, const std::string& stage) const;

  /// Gradient of the discrete harmonic function `values` at the boundary vertices, rows ordered as boundary():
  /// the tet-volume-weighted average of Section 2.5, minus the area-weighted mean of its normal component
  /// along the normals, so that the total boundary flux is zero as for any harmonic function.
  std::vector<Vec3> boundary_gradients(const Eigen::VectorXd& values) const;

  /// Outward unit normals of the tet boundary at boundary(), area weighted.
  const std::vector<Vec3>& boundary_normals() const { return boundary_normals_; }

  /// Smallest signed tet volume of the mesh with its vertices at `positions`.
  double min_volume(const std::vector<Vec3>& positions) const;

 private:
  struct Factorization;
  void assemble(const std::string& stage, bool analyze);
  void update_boundary_geometry();

  LinearSolver solver_kind_;
  TetMesh mesh_;
  std::vector<int> boundary_, interior_;
  std::vector<Vec3> boundary_normals_;
  std::vector<double> boundary_areas_;  ///< lumped: a third of the adjacent boundary face areas
  std::vector<std::array<int, 4>> boundary_faces_;  ///< boundary face (outward order) and the opposite vertex
  std::vector<int> slot_;  ///< per vertex: index into interior_ (>= 0) or -1 - index into boundary_
  std::unique_ptr<Factorization> factorization_;
};

}  // namespace foliate::detail
