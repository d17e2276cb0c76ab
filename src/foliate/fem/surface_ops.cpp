#include "foliate/fem/detail/surface_ops.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <Spectra/MatOp/SparseSymShiftSolve.h>
#include <Spectra/SymEigsShiftSolver.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "foliate/core/errors.hpp"
#include "foliate/mesh/measures.hpp"

namespace foliate::detail {
namespace {

using Triplet = Eigen::Triplet<double>;

/// Relative residual of the lumped transfer's CG: far below the FEM gradients' own error.
constexpr double kTransferTolerance = 1e-10;
constexpr int kTransferMaxIterations = 200;

void check_finite(const SpMat& m, const std::string& stage) {
  for (int k = 0; k < m.outerSize(); ++k) {
    for (SpMat::InnerIterator it(m, k); it; ++it) {
      if (!std::isfinite(it.value())) throw SolverError(stage + ": non-finite matrix entry");
    }
  }
}

}  // namespace

SpMat cotan_laplacian(const SurfaceMesh& mesh) {
  std::vector<Triplet> t;
  t.reserve(mesh.faces.size() * 12);
  for (const Face& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const int i = f[k], j = f[(k + 1) % 3], o = f[(k + 2) % 3];
      const Vec3 a = mesh.vertices[i] - mesh.vertices[o], b = mesh.vertices[j] - mesh.vertices[o];
      const double cross = a.cross(b).norm();
      // A degenerate face contributes nothing rather than an infinite weight.
      const double w = cross > 0 ? 0.5 * a.dot(b) / cross : 0.0;
      t.emplace_back(i, j, -w);
      t.emplace_back(j, i, -w);
      t.emplace_back(i, i, w);
      t.emplace_back(j, j, w);
    }
  }
  SpMat c(mesh.vertices.size(), mesh.vertices.size());
  c.setFromTriplets(t.begin(), t.end());
  return c;
}

double smallest_nonzero_eigenvalue(const SpMat& laplacian, const std::string& stage) {
  check_finite(laplacian, stage);
  const int n = int(laplacian.rows());
  if (n < 4) throw SolverError(stage + ": the surface has too few vertices for its Laplacian spectrum");
  // Shift-invert just below 0: the two eigenvalues nearest the shift are 0 (constants) and the one we want.
  const double sigma = -1e-8 * laplacian.diagonal().mean();
  Spectra::SparseSymShiftSolve<double> op(laplacian);
  Spectra::SymEigsShiftSolver<Spectra::SparseSymShiftSolve<double>> eigs(op, 2, std::min(n, 20), sigma);
  eigs.init();
  eigs.compute(Spectra::SortRule::LargestMagn, 1000, 1e-8);
  if (eigs.info() != Spectra::CompInfo::Successful) {
    throw SolverError(stage + ": the eigenvalue solver for the surface Laplacian did not converge");
  }
  const double mu = eigs.eigenvalues().maxCoeff();
  if (!(mu > 0) || !std::isfinite(mu)) throw SolverError(stage + ": the surface Laplacian has no positive eigenvalue");
  return mu;
}

Eigen::MatrixXd transfer_to_vertices(const SurfaceMesh& mesh, const SpMat& laplacian,
                                     const std::vector<SurfacePoint>& samples, const Eigen::MatrixXd& values,
                                     double eps1, bool lumped, const std::string& stage) {
  const int n = int(mesh.vertices.size());
  std::vector<Triplet> t;
  t.reserve(samples.size() * 3);
  for (std::size_t s = 0; s < samples.size(); ++s) {
    for (int k = 0; k < 3; ++k) t.emplace_back(int(s), mesh.faces[samples[s].face][k], samples[s].bary[k]);
  }
  SpMat b(samples.size(), n);
  b.setFromTriplets(t.begin(), t.end());
  const SpMat bt = b.transpose();
  const Eigen::VectorXd weight = bt * Eigen::VectorXd::Ones(b.rows());
  SpMat normal;
  if (lumped) {
    // diag(B^T 1) + eps1^2 C+, C+ the Laplacian of the non-negative cotangent weights: an M-matrix (see header).
    Eigen::VectorXd diagonal = weight;
    std::vector<Triplet> m;
    m.reserve(laplacian.nonZeros() + n);
    for (int k = 0; k < laplacian.outerSize(); ++k) {
      for (SpMat::InnerIterator it(laplacian, k); it; ++it) {
        if (it.row() == it.col()) continue;
        const double w = (eps1 * eps1) * std::max(-it.value(), 0.0);
        m.emplace_back(int(it.row()), int(it.col()), -w);
        diagonal[it.row()] += w;
      }
    }
    for (int i = 0; i < n; ++i) m.emplace_back(i, i, diagonal[i]);
    normal.resize(n, n);
    normal.setFromTriplets(m.begin(), m.end());
  } else {
    normal = bt * b + (eps1 * eps1) * laplacian;
  }
  check_finite(normal, stage);
  if (!values.allFinite()) throw SolverError(stage + ": non-finite values to transfer");
  const Eigen::MatrixXd rhs = bt * values;
  if (lumped) {
    // Where samples fall the diagonal diag(B^T 1) is of order 1 against eps1^2 cotangent weights, so
    // Jacobi-preconditioned CG converges in a few iterations, far cheaper than a sparse factorization per
    // call. A large region without samples (tets much coarser than M) converges slowly: factorize then.
    // The guess is each vertex's own sample mean (the samples' mean where none falls), exact for constants.
    const Eigen::RowVectorXd mean = values.colwise().mean();
    Eigen::MatrixXd guess(n, values.cols());
    for (int i = 0; i < n; ++i) guess.row(i) = weight[i] > 0 ? Eigen::RowVectorXd(rhs.row(i) / weight[i]) : mean;
    Eigen::ConjugateGradient<SpMat, Eigen::Lower | Eigen::Upper> cg(normal);
    cg.setTolerance(kTransferTolerance);
    cg.setMaxIterations(kTransferMaxIterations);
    Eigen::MatrixXd x = cg.solveWithGuess(rhs, guess);
    if (cg.info() == Eigen::Success && x.allFinite()) return x;
  }
  Eigen::SimplicialLDLT<SpMat> solver(normal);
  if (solver.info() != Eigen::Success) throw SolverError(stage + ": the transfer system (Eq. 15) is singular");
  Eigen::MatrixXd x = solver.solve(rhs);
  if (solver.info() != Eigen::Success || !x.allFinite()) {
    throw SolverError(stage + ": the transfer solve (Eq. 15) failed");
  }
  return x;
}

std::vector<Vec3> regularized_positions(const SpMat& laplacian, const std::vector<Vec3>& target, double weight,
                                        const std::string& stage) {
  const int n = int(target.size());
  SpMat id(n, n);
  id.setIdentity();
  const SpMat normal = id + (weight * weight) * (laplacian.transpose() * laplacian);
  check_finite(normal, stage);
  Eigen::MatrixXd rhs(n, 3);
  for (int i = 0; i < n; ++i) rhs.row(i) = target[i].transpose();
  if (!rhs.allFinite()) throw SolverError(stage + ": non-finite target positions");
  Eigen::SimplicialLDLT<SpMat> solver(normal);
  if (solver.info() != Eigen::Success) throw SolverError(stage + ": the evolution system (Eq. 16) is singular");
  const Eigen::MatrixXd x = solver.solve(rhs);
  if (solver.info() != Eigen::Success || !x.allFinite()) throw SolverError(stage + ": the evolution solve (Eq. 16) failed");
  std::vector<Vec3> out(n);
  for (int i = 0; i < n; ++i) out[i] = x.row(i).transpose();
  return out;
}

double eq16_move_bound(const SpMat& laplacian, const std::vector<Vec3>& vertices, double eps2) {
  if (!(eps2 > 0)) return 0.0;
  const double lambda_max = (laplacian.cwiseAbs().transpose() * Eigen::VectorXd::Ones(laplacian.rows())).maxCoeff();
  double mu_bound = std::numeric_limits<double>::infinity();
  for (int c = 0; c < 3; ++c) {
    Eigen::VectorXd x(laplacian.rows());
    for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = vertices[i][c];
    x.array() -= x.mean();
    const double xx = x.squaredNorm();
    if (xx > 0) mu_bound = std::min(mu_bound, x.dot(laplacian * x) / xx);
  }
  const double effect = eps2 * mu_bound * lambda_max;
  return effect * effect;
}

int relax_thin_parts(SurfaceMesh& mesh, double delta, int iterations) {
  const int n = int(mesh.vertices.size());
  const std::vector<std::vector<int>> ring = vertex_neighbours(mesh);
  std::vector<double> reach(n, 0.0);
  for (int i = 0; i < n; ++i) {
    for (int j : ring[i]) reach[i] += (mesh.vertices[j] - mesh.vertices[i]).norm();
    if (!ring[i].empty()) reach[i] *= delta / double(ring[i].size());
  }
  std::vector<char> moves = thin_vertices(mesh, vertex_normals(mesh), reach);
  const int thin = int(std::count(moves.begin(), moves.end(), 1));
  if (thin == 0) return 0;
  std::vector<char> thin_flag = moves;
  for (int i = 0; i < n; ++i) {
    if (thin_flag[i]) {
      for (int j : ring[i]) moves[j] = 1;
    }
  }
  for (int it = 0; it < iterations; ++it) {
    const std::vector<Vec3> normal = vertex_normals(mesh);
    std::vector<Vec3> next = mesh.vertices;
    for (int i = 0; i < n; ++i) {
      if (!moves[i]) continue;
      Vec3 mean = Vec3::Zero();
      for (int j : ring[i]) mean += mesh.vertices[j];
      Vec3 d = mean / double(ring[i].size()) - mesh.vertices[i];
      const double inward = d.dot(normal[i]);
      if (inward < 0) d -= inward * normal[i];
      next[i] += d;
    }
    mesh.vertices.swap(next);
  }
  return thin;
}

Vec3 evaluate(const SurfaceMesh& mesh, const std::vector<Vec3>& positions, const SurfacePoint& p) {
  const Face& f = mesh.faces[p.face];
  return p.bary[0] * positions[f[0]] + p.bary[1] * positions[f[1]] + p.bary[2] * positions[f[2]];
}

}  // namespace foliate::detail
