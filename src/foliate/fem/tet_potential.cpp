#include "foliate/fem/detail/tet_potential.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/LU>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <unordered_map>

#include "foliate/core/errors.hpp"

namespace foliate::detail {
namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Triplet = Eigen::Triplet<double>;

/// Gradients of the four barycentric (hat) functions of a tet, and its signed volume.
struct TetGeometry {
  std::array<Vec3, 4> grad;
  double volume;
};

TetGeometry tet_geometry(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3) {
  Eigen::Matrix3d d;
  d.col(0) = p1 - p0;
  d.col(1) = p2 - p0;
  d.col(2) = p3 - p0;
  TetGeometry g;
  g.volume = d.determinant() / 6.0;
  const Eigen::Matrix3d inv = d.inverse();
  g.grad[1] = inv.row(0).transpose();
  g.grad[2] = inv.row(1).transpose();
  g.grad[3] = inv.row(2).transpose();
  g.grad[0] = -(g.grad[1] + g.grad[2] + g.grad[3]);
  return g;
}

std::array<int, 3> sorted(int a, int b, int c) {
  std::array<int, 3> k{a, b, c};
  std::sort(k.begin(), k.end());
  return k;
}

struct FaceHash {
  std::size_t operator()(const std::array<int, 3>& k) const {
    std::size_t h = std::size_t(k[0]) * 73856093u;
    h ^= std::size_t(k[1]) * 19349663u + (h << 6);
    h ^= std::size_t(k[2]) * 83492791u + (h >> 2);
    return h;
  }
};

}  // namespace

/// The factorization of L_II and the coupling block L_IB. Both solvers keep their symbolic analysis across
/// refactorizations, which is what tet reuse between regenerations buys (Section 2.8).
struct TetPotential::Factorization {
  SpMat l_ii, l_ib;
  Eigen::CholmodSupernodalLLT<SpMat> cholmod;
  Eigen::SimplicialLDLT<SpMat> ldlt;
};

TetPotential::TetPotential(LinearSolver solver)
    : solver_kind_(solver), factorization_(std::make_unique<Factorization>()) {}
TetPotential::~TetPotential() = default;

void TetPotential::set_mesh(TetMesh mesh, const std::string& stage) {
  mesh_ = std::move(mesh);
  // Boundary faces of a tet mesh are the faces owned by exactly one tet.
  // Per face key: how many tets own it, and the last owner's face with its opposite vertex.
  struct Owner {
    int count = 0;
    std::array<int, 4> face{};
  };
  std::unordered_map<std::array<int, 3>, Owner, FaceHash> owners;
  owners.reserve(mesh_.tets.size() * 3);
  for (const auto& t : mesh_.tets) {
    const std::array<std::array<int, 4>, 4> faces{{{t[1], t[2], t[3], t[0]},
                                                   {t[0], t[2], t[3], t[1]},
                                                   {t[0], t[1], t[3], t[2]},
                                                   {t[0], t[1], t[2], t[3]}}};
    for (const auto& f : faces) {
      Owner& o = owners[sorted(f[0], f[1], f[2])];
      ++o.count;
      o.face = f;
    }
  }
  std::vector<char> on_boundary(mesh_.vertices.size(), 0);
  boundary_faces_.clear();
  for (const auto& [key, o] : owners) {
    if (o.count == 1) {
      for (int v : key) on_boundary[v] = 1;
      // Orient the face away from its tet's opposite vertex (outward); tets never invert between
      // regenerations, so the order stays outward when the vertices move.
      std::array<int, 4> f = o.face;
      const Vec3& a = mesh_.vertices[f[0]];
      const Vec3 n = (mesh_.vertices[f[1]] - a).cross(mesh_.vertices[f[2]] - a);
      if (n.dot(mesh_.vertices[f[3]] - a) > 0) std::swap(f[1], f[2]);
      boundary_faces_.push_back(f);
    }
  }
  boundary_.clear();
  interior_.clear();
  slot_.assign(mesh_.vertices.size(), 0);
  for (int v = 0; v < int(mesh_.vertices.size()); ++v) {
    if (on_boundary[v]) {
      slot_[v] = -1 - int(boundary_.size());
      boundary_.push_back(v);
    } else {
      slot_[v] = int(interior_.size());
      interior_.push_back(v);
    }
  }
  if (boundary_.empty() || interior_.empty()) {
    throw SolverError(stage + ": the tet mesh has no " + (boundary_.empty() ? "boundary" : "interior") + " vertex");
  }
  assemble(stage, true);
}

void TetPotential::update_boundary_geometry() {
  const int nb = int(boundary_.size());
  boundary_normals_.assign(nb, Vec3::Zero());
  boundary_areas_.assign(nb, 0.0);
  for (const auto& f : boundary_faces_) {
    const Vec3& a = mesh_.vertices[f[0]];
    const Vec3 n = 0.5 * (mesh_.vertices[f[1]] - a).cross(mesh_.vertices[f[2]] - a);
    for (int k = 0; k < 3; ++k) {
      const int b = -1 - slot_[f[k]];
      boundary_normals_[b] += n;
      boundary_areas_[b] += n.norm() / 3.0;
    }
  }
  for (Vec3& n : boundary_normals_) n.normalize();
}

void TetPotential::set_positions(std::vector<Vec3> positions, const std::string& stage) {
  if (positions.size() != mesh_.vertices.size()) throw SolverError(stage + ": vertex count changed");
  mesh_.vertices = std::move(positions);
  assemble(stage, false);
}

void TetPotential::assemble(const std::string& stage, bool analyze) {
  const int ni = int(interior_.size()), nb = int(boundary_.size());
  std::vector<Triplet> tii, tib;
  tii.reserve(mesh_.tets.size() * 10);
  tib.reserve(mesh_.tets.size() * 4);
  for (const auto& t : mesh_.tets) {
    const TetGeometry g = tet_geometry(mesh_.vertices[t[0]], mesh_.vertices[t[1]], mesh_.vertices[t[2]],
                                       mesh_.vertices[t[3]]);
    if (!(g.volume > 0) || !std::isfinite(g.volume)) {
      throw SolverError(stage + ": a tet is degenerate or inverted (volume " + std::to_string(g.volume) + ")");
    }
    for (int a = 0; a < 4; ++a) {
      const int ra = slot_[t[a]];
      for (int b = 0; b < 4; ++b) {
        const double k = g.volume * g.grad[a].dot(g.grad[b]);
        const int cb = slot_[t[b]];
        // Dirichlet rows (ra < 0) are not assembled: those values are given.
        if (ra >= 0 && cb >= 0) tii.emplace_back(ra, cb, k);
        if (ra >= 0 && cb < 0) tib.emplace_back(ra, -1 - cb, k);
      }
    }
  }
  for (const auto& tr : tii) {
    if (!std::isfinite(tr.value())) throw SolverError(stage + ": non-finite stiffness entry");
  }
  Factorization& f = *factorization_;
  f.l_ii.resize(ni, ni);
  f.l_ii.setFromTriplets(tii.begin(), tii.end());
  f.l_ib.resize(ni, nb);
  f.l_ib.setFromTriplets(tib.begin(), tib.end());
  update_boundary_geometry();
  bool ok = false;
  if (solver_kind_ == LinearSolver::kCholmodSupernodal) {
    if (analyze) f.cholmod.analyzePattern(f.l_ii);
    f.cholmod.factorize(f.l_ii);
    ok = f.cholmod.info() == Eigen::Success;
  } else {
    if (analyze) f.ldlt.analyzePattern(f.l_ii);
    f.ldlt.factorize(f.l_ii);
    ok = f.ldlt.info() == Eigen::Success;
  }
  if (!ok) throw SolverError(stage + ": the Cholesky factorization of the tet stiffness matrix failed");
}

Eigen::MatrixXd TetPotential::solve_dirichlet(const Eigen::MatrixXd& boundary_values, const std::string& stage) const {
  if (boundary_values.rows() != Eigen::Index(boundary_.size())) {
    throw SolverError(stage + ": boundary value count does not match the tet mesh");
  }
  if (!boundary_values.allFinite()) throw SolverError(stage + ": non-finite boundary values");
  const Factorization& f = *factorization_;
  const Eigen::MatrixXd rhs = -(f.l_ib * boundary_values);
  Eigen::MatrixXd x_i;
  bool ok = false;
  if (solver_kind_ == LinearSolver::kCholmodSupernodal) {
    x_i = f.cholmod.solve(rhs);
    ok = f.cholmod.info() == Eigen::Success;
  } else {
    x_i = f.ldlt.solve(rhs);
    ok = f.ldlt.info() == Eigen::Success;
  }
  if (!ok || !x_i.allFinite()) throw SolverError(stage + ": the Dirichlet solve on the tet mesh failed");
  Eigen::MatrixXd x(mesh_.vertices.size(), boundary_values.cols());
  for (std::size_t k = 0; k < interior_.size(); ++k) x.row(interior_[k]) = x_i.row(k);
  for (std::size_t k = 0; k < boundary_.size(); ++k) x.row(boundary_[k]) = boundary_values.row(k);
  return x;
}

std::vector<Vec3> TetPotential::boundary_gradients(const Eigen::VectorXd& values) const {
  const int nb = int(boundary_.size());
  std::vector<Vec3> sum(nb, Vec3::Zero());
  std::vector<double> weight(nb, 0.0);
  for (const auto& t : mesh_.tets) {
    bool touches = false;
    for (int v : t) touches = touches || slot_[v] < 0;
    if (!touches) continue;
    const TetGeometry g = tet_geometry(mesh_.vertices[t[0]], mesh_.vertices[t[1]], mesh_.vertices[t[2]],
                                       mesh_.vertices[t[3]]);
    Vec3 grad = Vec3::Zero();
    for (int a = 0; a < 4; ++a) grad += values[t[a]] * g.grad[a];
    for (int v : t) {
      if (slot_[v] >= 0) continue;
      sum[-1 - slot_[v]] += g.volume * grad;
      weight[-1 - slot_[v]] += g.volume;
    }
  }
  // Section 2.5's average lags a quarter tet into the domain, which biases the normal derivative. A harmonic
  // function has zero total boundary flux: remove the area-weighted mean normal derivative (one constant).
  double mean_flux = 0.0, area = 0.0;
  for (int k = 0; k < nb; ++k) {
    sum[k] /= weight[k];
    mean_flux += boundary_areas_[k] * sum[k].dot(boundary_normals_[k]);
    area += boundary_areas_[k];
  }
  mean_flux /= area;
  for (int k = 0; k < nb; ++k) sum[k] -= mean_flux * boundary_normals_[k];
  return sum;
}

double TetPotential::min_volume(const std::vector<Vec3>& p) const {
  double vmin = std::numeric_limits<double>::infinity();
  for (const auto& t : mesh_.tets) {
    const double v = (p[t[1]] - p[t[0]]).dot((p[t[2]] - p[t[0]]).cross(p[t[3]] - p[t[0]])) / 6.0;
    vmin = std::min(vmin, v);
  }
  return vmin;
}

}  // namespace foliate::detail
