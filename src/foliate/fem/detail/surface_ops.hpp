#pragma once
// Operators on the free surface mesh M used by the FEM backend: the cotangent Laplacian, its smallest
// non-zero eigenvalue (Section 2.7), closest-point projection onto M, the regularized least-squares transfer
// of Eq. 15 and the regularized position update of Eq. 16. Internal to the FEM backend.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "foliate/mesh/surface_mesh.hpp"

namespace foliate::detail {

using SpMat = Eigen::SparseMatrix<double>;

/// The cotangent stiffness matrix of M: symmetric positive semi-definite, rows sum to zero. Its entries are
/// dimensionless (cotangents), so every use below is invariant under scaling of the inverted domain.
SpMat cotan_laplacian(const SurfaceMesh& mesh);

/// Smallest non-zero eigenvalue of a connected surface's cotangent Laplacian (Spectra, shift-invert near 0).
double smallest_nonzero_eigenvalue(const SpMat& laplacian, const std::string& stage);

/// A point on M: face index and barycentric coordinates in it.
struct SurfacePoint {
  int face = -1;
  Vec3 bary = Vec3::Zero();
};

/// Closest points on M of `points` (CGAL AABB tree).
std::vector<SurfacePoint> project_onto(const SurfaceMesh& mesh, const std::vector<Vec3>& points);

/// Eq. 15: X minimizing |B X - values|^2 + eps1^2 X^T C X, with B the barycentric matrix of `samples` on M and
/// C = cotan_laplacian(M). X^T C X is the area-weighted Dirichlet energy sum_f A_f |grad_M X|^2, i.e. the paper's
/// |eps1 G_M X|^2 with G_M's rows weighted by sqrt(face area): dimensionless, so eps1 does not depend on the
/// size of the inverted domain. Columns are transferred independently; rows of X are M's vertices.
/// With `lumped`, the normal matrix B^T B is replaced by its row sums diag(B^T 1) and negative cotangent weights
/// are dropped from C: the system matrix is then an M-matrix whose inverse maps constants to themselves, so every
/// vertex value is a convex combination of the sample values (no overshoot; positive samples stay positive).
Eigen::MatrixXd transfer_to_vertices(const SurfaceMesh& mesh, const SpMat& laplacian,
                                     const std::vector<SurfacePoint>& samples, const Eigen::MatrixXd& values,
                                     double eps1, bool lumped, const std::string& stage);

/// Eq. 16: positions X minimizing |X - target|^2 + (eps2 mu)^2 |C X|^2 (one solve per coordinate).
std::vector<Vec3> regularized_positions(const SpMat& laplacian, const std::vector<Vec3>& target, double weight,
                                        const std::string& stage);

/// Eq. 16 moves the positions by at most (eps2 mu lambda_max)^2 relatively (|X - target| <= that times
/// |target|, target = `vertices`): this returns an upper bound of it without the eigen-solve. Any vector orthogonal
/// to the constants bounds mu from above (Rayleigh quotient), and the largest absolute row sum bounds lambda_max
/// (Gershgorin; l is symmetric). 0 for eps2 <= 0.
double eq16_move_bound(const SpMat& laplacian, const std::vector<Vec3>& vertices, double eps2);

/// Below this relative move (a picometre on a metre) the FEM backend skips Eq. 16 and its eigen-solve; with the
/// paper's eps2 = 6e-7 that holds on every shape measured (docs/fem.md).
constexpr double kEq16Negligible = 1e-12;

/// Per vertex i of M: whether the segment from `x_i - reach[i] directions[i]` to `x_i + reach[i] directions[i]`
/// meets a face of M not incident to the vertex (CGAL AABB tree). With unit normals as directions: whether the
/// domain or its complement is thinner than `reach` there.
std::vector<char> thin_vertices(const SurfaceMesh& mesh, const std::vector<Vec3>& directions,
                                const std::vector<double>& reach);

/// Relaxes the parts of M that are thinner than its resolution: a vertex is *thin* when the segment through it
/// along its normal, `delta` of its mean edge length to each side, meets a face of M not incident to it (a
/// collapsed thread, a fold, two sheets about to touch; thin_vertices). Thin vertices and their 1-ring are moved
/// `iterations` times to the mean of their neighbours (Jacobi), without the component of the move against the
/// outward normal, so the relaxation never shrinks the domain locally. Returns the number of thin vertices.
int relax_thin_parts(SurfaceMesh& mesh, double delta, int iterations);

/// Evaluates a point of M given by `p` on vertex positions `positions` (M's connectivity).
Vec3 evaluate(const SurfaceMesh& mesh, const std::vector<Vec3>& positions, const SurfacePoint& p);

}  // namespace foliate::detail
