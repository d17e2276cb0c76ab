#include "foliate/levelset/potential_solver.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "foliate/core/errors.hpp"

namespace foliate {
namespace {

// Damped Jacobi: 6/7 is the optimal smoothing weight of the 3D 7-point Laplacian, and any weight <= 1
// keeps the smoother convergent for the Dirichlet-modified diagonal (it only grows).
constexpr float kJacobiWeight = 6.0f / 7.0f;
// Coarsening stops when a level gets this thin; the coarsest level is then smoothed this many times.
constexpr int kMinCoarseDim = 8;
constexpr int kCoarsestSweeps = 40;

// One multigrid level: a box of cells; unknowns are the cells with inv_diag > 0.
struct Level {
  std::array<int, 3> dims{0, 0, 0};
  std::vector<float> diag, inv_diag, e, r, t;
  std::size_t size() const { return static_cast<std::size_t>(dims[0]) * dims[1] * dims[2]; }
  std::size_t sx() const { return 1; }
  std::size_t sy() const { return static_cast<std::size_t>(dims[0]); }
  std::size_t sz() const { return static_cast<std::size_t>(dims[0]) * dims[1]; }
};

// Runs f(z) for every interior plane z of a box with nz planes, in parallel.
template <typename F>
void for_planes(int nz, const F& f) {
  tbb::parallel_for(tbb::blocked_range<int>(1, nz - 1), [&](const tbb::blocked_range<int>& r) {
    for (int z = r.begin(); z != r.end(); ++z) f(z);
  });
}

// Runs f(begin, end) over [0, n) in parallel chunks.
template <typename F>
void for_chunks(std::size_t n, const F& f) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1 << 14),
                    [&](const tbb::blocked_range<std::size_t>& r) { f(r.begin(), r.end()); });
}

// out = rhs - A v over the unknowns (0 elsewhere); A v = diag v - sum of the 6 neighbours, since v is 0
// off the unknowns. With rhs == nullptr, out = A v.
template <typename T, typename D>
void residual(const std::array<int, 3>& dims, const D* diag, const T* v, const T* rhs, T* out) {
  const std::size_t sy = dims[0], sz = static_cast<std::size_t>(dims[0]) * dims[1];
  for_planes(dims[2], [&](int z) {
    for (int y = 1; y < dims[1] - 1; ++y) {
      const std::size_t row = sy * y + sz * z;
      for (int x = 1; x < dims[0] - 1; ++x) {
        const std::size_t i = row + x;
        const T av = T(diag[i]) * v[i] - (v[i - 1] + v[i + 1] + v[i - sy] + v[i + sy] + v[i - sz] + v[i + sz]);
        const T value = rhs ? rhs[i] - av : av;
        out[i] = diag[i] > 0 ? value : T(0);
      }
    }
  });
}

// e += inv_diag * (r - A e), through the level's scratch t.
void jacobi_sweep(Level& l) {
  residual(l.dims, l.diag.data(), l.e.data(), l.r.data(), l.t.data());
  for_chunks(l.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) l.e[i] += l.inv_diag[i] * l.t[i];
  });
}

// Fine index i has the coarse parent i / 2 + 1 (weight 3/4) and the coarse neighbour parent + (i odd ? 1 : -1)
// (weight 1/4): trilinear interpolation between cell centres. Coarse index c gathers fine 2c-3 .. 2c.
void prolong_add(const Level& coarse, Level& fine) {
  const std::array<int, 3>& fd = fine.dims;
  const std::size_t csy = coarse.sy(), csz = coarse.sz();
  for_planes(fd[2], [&](int z) {
    const int cz = z / 2 + 1, oz = (z & 1) ? 1 : -1;
    for (int y = 1; y < fd[1] - 1; ++y) {
      const int cy = y / 2 + 1, oy = (y & 1) ? 1 : -1;
      for (int x = 1; x < fd[0] - 1; ++x) {
        const std::size_t fi = x + fine.sy() * y + fine.sz() * z;
        if (!(fine.diag[fi] > 0)) continue;
        const int cx = x / 2 + 1, ox = (x & 1) ? 1 : -1;
        const float* e = coarse.e.data() + cx + csy * cy + csz * cz;
        const std::ptrdiff_t dx = ox, dy = oy * static_cast<std::ptrdiff_t>(csy),
                             dz = oz * static_cast<std::ptrdiff_t>(csz);
        const float v = 27.f * e[0] + 9.f * (e[dx] + e[dy] + e[dz]) + 3.f * (e[dx + dy] + e[dx + dz] + e[dy + dz]) +
                        e[dx + dy + dz];
        fine.e[fi] += v * (1.f / 64.f);
      }
    }
  });
}

// coarse.r = 4 * P^T t / 8: the transpose of prolong_add (so the V-cycle is symmetric), scaled by the
// ratio of coarse to fine index-unit Laplacians (h^2 / H^2 = 1/4).
void restrict_residual(const Level& fine, Level& coarse) {
  const std::array<int, 3>& fd = fine.dims;
  const std::array<int, 3>& cd = coarse.dims;
  static constexpr float w[4] = {0.25f, 0.75f, 0.75f, 0.25f};
  for_planes(cd[2], [&](int cz) {
    for (int cy = 1; cy < cd[1] - 1; ++cy) {
      for (int cx = 1; cx < cd[0] - 1; ++cx) {
        const std::size_t ci = cx + coarse.sy() * cy + coarse.sz() * cz;
        if (!(coarse.diag[ci] > 0)) {
          coarse.r[ci] = 0.f;
          continue;
        }
        const int x0 = 2 * cx - 3, y0 = 2 * cy - 3, z0 = 2 * cz - 3;
        if (x0 >= 0 && y0 >= 0 && z0 >= 0 && x0 + 3 < fd[0] && y0 + 3 < fd[1] && z0 + 3 < fd[2]) {
          // All 64 children in the box (every coarse cell but the outer two layers): no bounds checks, and
          // the weights factored per row.
          const float* t = fine.t.data() + x0 + fine.sy() * y0 + fine.sz() * z0;
          float sum = 0.f;
          for (int a = 0; a < 4; ++a) {
            float plane = 0.f;
            for (int b = 0; b < 4; ++b) {
              const float* row = t + fine.sz() * a + fine.sy() * b;
              plane += w[b] * (0.25f * (row[0] + row[3]) + 0.75f * (row[1] + row[2]));
            }
            sum += w[a] * plane;
          }
          coarse.r[ci] = 0.5f * sum;
          continue;
        }
        float sum = 0.f;
        for (int a = 0; a < 4; ++a) {
          const int z = 2 * cz - 3 + a;
          if (z < 0 || z >= fd[2]) continue;
          for (int b = 0; b < 4; ++b) {
            const int y = 2 * cy - 3 + b;
            if (y < 0 || y >= fd[1]) continue;
            const float wzy = w[a] * w[b];
            const std::size_t row = fine.sy() * y + fine.sz() * z;
            for (int c = 0; c < 4; ++c) {
              const int x = 2 * cx - 3 + c;
              if (x < 0 || x >= fd[0]) continue;
              sum += wzy * w[c] * fine.t[row + x];
            }
          }
        }
        coarse.r[ci] = 0.5f * sum;
      }
    }
  });
}

}  // namespace

struct SolverWorkspace::Buffers {
  std::vector<Level> levels;  ///< multigrid levels, the fine one first; only the first `used` are current
  std::vector<unsigned char> open, coarse_open;
  std::vector<double> r, z, q, ap;
};

SolverWorkspace::SolverWorkspace() : buffers_(std::make_unique<Buffers>()) {}
SolverWorkspace::~SolverWorkspace() = default;

namespace {

// The V-cycle over the workspace's levels (vectors are reassigned, so their memory is reused).
class Multigrid {
 public:
  Multigrid(const DirichletProblem& p, int sweeps, SolverWorkspace::Buffers& b)
      : sweeps_(sweeps), levels_(b.levels) {
    if (levels_.empty()) levels_.emplace_back();
    Level& fine = levels_.front();
    fine.dims = p.dims;
    fine.diag = p.diagonal;
    allocate(fine);
    used_ = 1;
    // Coarse unknowns: any unknown child. The coarse operator is the plain 7-point Laplacian with
    // Dirichlet 0 on the other coarse cells: it misplaces the boundary by up to one coarse voxel, which
    // only weakens the preconditioner (CG corrects it). With an open boundary the coarse cells outside the
    // fine box (or over its outer layer) are left out of the stencil instead, as the fine level's nearly
    // Neumann Robin faces are: Dirichlet 0 there took 17 CG iterations against 12 on the exterior ball
    // of 24 cells (tests/levelset/test_potential_solver.cpp).
    std::vector<unsigned char>& open = b.open;
    open.clear();
    if (p.open_boundary) {
      open.assign(fine.size(), 0);
      for (int z = 0; z < fine.dims[2]; ++z)
        for (int y = 0; y < fine.dims[1]; ++y)
          for (int x = 0; x < fine.dims[0]; ++x)
            open[x + fine.sy() * y + fine.sz() * z] = x == 0 || y == 0 || z == 0 || x == fine.dims[0] - 1 ||
                                                      y == fine.dims[1] - 1 || z == fine.dims[2] - 1;
    }
    while (true) {
      if (std::min({levels_[used_ - 1].dims[0], levels_[used_ - 1].dims[1], levels_[used_ - 1].dims[2]}) <=
          kMinCoarseDim) {
        break;
      }
      if (levels_.size() == used_) levels_.emplace_back();
      const Level& f = levels_[used_ - 1];
      Level& c = levels_[used_];
      for (int k = 0; k < 3; ++k) c.dims[k] = f.dims[k] / 2 + 3;
      c.diag.assign(c.size(), 0.f);
      for (int z = 1; z < f.dims[2] - 1; ++z)
        for (int y = 1; y < f.dims[1] - 1; ++y)
          for (int x = 1; x < f.dims[0] - 1; ++x)
            if (f.diag[x + f.sy() * y + f.sz() * z] > 0)
              c.diag[(x / 2 + 1) + c.sy() * (y / 2 + 1) + c.sz() * (z / 2 + 1)] = 6.f;
      if (!open.empty()) {
        // A coarse cell is open when it is not an unknown and one of its children (fine 2c - 2, 2c - 1 per
        // axis) is open or lies outside the fine box.
        std::vector<unsigned char>& copen = b.coarse_open;
        copen.assign(c.size(), 0);
        for (int z = 0; z < c.dims[2]; ++z)
          for (int y = 0; y < c.dims[1]; ++y)
            for (int x = 0; x < c.dims[0]; ++x) {
              const std::size_t ci = x + c.sy() * y + c.sz() * z;
              if (c.diag[ci] > 0) continue;
              bool o = false;
              for (int k = 0; k < 8 && !o; ++k) {
                const int fx = 2 * x - 2 + (k & 1), fy = 2 * y - 2 + ((k >> 1) & 1), fz = 2 * z - 2 + (k >> 2);
                o = fx < 0 || fy < 0 || fz < 0 || fx >= f.dims[0] || fy >= f.dims[1] || fz >= f.dims[2] ||
                    open[fx + f.sy() * fy + f.sz() * fz];
              }
              copen[ci] = o;
            }
        for (int z = 1; z < c.dims[2] - 1; ++z)
          for (int y = 1; y < c.dims[1] - 1; ++y)
            for (int x = 1; x < c.dims[0] - 1; ++x) {
              const std::size_t ci = x + c.sy() * y + c.sz() * z;
              if (!(c.diag[ci] > 0)) continue;
              const int n = copen[ci - 1] + copen[ci + 1] + copen[ci - c.sy()] + copen[ci + c.sy()] +
                            copen[ci - c.sz()] + copen[ci + c.sz()];
              c.diag[ci] = std::max(6.f - float(n), 0.5f);
            }
        open.swap(copen);
      }
      allocate(c);
      ++used_;
    }
  }

  int levels() const { return static_cast<int>(used_); }

  /// z = M r: one V-cycle from a zero guess.
  void apply(const std::vector<double>& r, std::vector<double>& z) {
    Level& fine = levels_.front();
    for_chunks(r.size(), [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) fine.r[i] = static_cast<float>(r[i]);
    });
    vcycle(0);
    for_chunks(r.size(), [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) z[i] = fine.e[i];
    });
  }

 private:
  static void allocate(Level& l) {
    const std::size_t n = l.size();
    l.inv_diag.resize(n);
    for (std::size_t i = 0; i < n; ++i) l.inv_diag[i] = l.diag[i] > 0 ? kJacobiWeight / l.diag[i] : 0.f;
    l.e.assign(n, 0.f);
    l.r.assign(n, 0.f);
    l.t.assign(n, 0.f);
  }

  void vcycle(std::size_t k) {
    Level& l = levels_[k];
    for_chunks(l.size(), [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) l.e[i] = l.inv_diag[i] * l.r[i];
    });
    const bool coarsest = k + 1 == used_;
    const int pre = coarsest ? kCoarsestSweeps : sweeps_;
    for (int s = 1; s < pre; ++s) jacobi_sweep(l);
    if (coarsest) return;
    residual(l.dims, l.diag.data(), l.e.data(), l.r.data(), l.t.data());
    restrict_residual(l, levels_[k + 1]);
    vcycle(k + 1);
    prolong_add(levels_[k + 1], l);
    for (int s = 0; s < sweeps_; ++s) jacobi_sweep(l);
  }

  int sweeps_;
  std::vector<Level>& levels_;
  std::size_t used_ = 0;
};

// Deterministic: fixed chunks summed in a fixed order, so a run repeats to the last bit.
double dot(const std::vector<double>& a, const std::vector<double>& b) {
  return tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, a.size(), 1 << 14), 0.0,
      [&](const tbb::blocked_range<std::size_t>& r, double s) {
        for (std::size_t i = r.begin(); i < r.end(); ++i) s += a[i] * b[i];
        return s;
      },
      [](double x, double y) { return x + y; }, tbb::simple_partitioner());
}

}  // namespace

void DirichletProblem::reset(const std::array<int, 3>& d) {
  dims = d;
  diagonal.assign(size(), 0.f);
  rhs.assign(size(), 0.0);
}

void apply_dirichlet_operator(const DirichletProblem& p, const std::vector<double>& x, std::vector<double>& y) {
  y.assign(p.size(), 0.0);
  residual<double, float>(p.dims, p.diagonal.data(), x.data(), nullptr, y.data());
}

PotentialSolveResult solve_dirichlet(const DirichletProblem& p, std::vector<double>& x,
                                     const PotentialSolverOptions& options, SolverWorkspace* workspace) {
  const std::size_t n = p.size();
  if (p.diagonal.size() != n || p.rhs.size() != n || x.size() != n) {
    throw SolverError("levelset potential: the problem arrays do not match the box size");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(p.diagonal[i]) || !std::isfinite(p.rhs[i]) || !std::isfinite(x[i])) {
      throw SolverError("levelset potential: non-finite " +
                        std::string(!std::isfinite(p.diagonal[i]) ? "coefficient" : !std::isfinite(p.rhs[i]) ? "right-hand side" : "initial guess") +
                        " at box cell " + std::to_string(i % p.dims[0]) + "," + std::to_string(i / p.dims[0] % p.dims[1]) + "," +
                        std::to_string(i / p.dims[0] / p.dims[1]) + " of " + std::to_string(p.dims[0]) + "x" +
                        std::to_string(p.dims[1]) + "x" + std::to_string(p.dims[2]));
    }
    if (!(p.diagonal[i] > 0)) x[i] = 0.0;
  }
  PotentialSolveResult result;
  const double bnorm = std::sqrt(dot(p.rhs, p.rhs));
  if (bnorm == 0.0) {
    std::fill(x.begin(), x.end(), 0.0);
    result.converged = true;
    return result;
  }
  std::unique_ptr<SolverWorkspace> own;  // only for a caller that keeps no workspace
  if (!workspace) workspace = (own = std::make_unique<SolverWorkspace>()).get();
  SolverWorkspace::Buffers& buffers = workspace->buffers();
  std::unique_ptr<Multigrid> mg;
  if (options.multigrid) mg = std::make_unique<Multigrid>(p, options.smoothing_sweeps, buffers);
  result.levels = mg ? mg->levels() : 1;
  auto precondition = [&](const std::vector<double>& r, std::vector<double>& z) {
    if (mg) {
      mg->apply(r, z);
    } else {
      for (std::size_t i = 0; i < n; ++i) z[i] = p.diagonal[i] > 0 ? r[i] / p.diagonal[i] : 0.0;
    }
  };

  std::vector<double>&r = buffers.r, &z = buffers.z, &q = buffers.q, &ap = buffers.ap;
  // residual() writes the interior only: the box's outer layer must read 0.
  r.assign(n, 0.0);
  z.resize(n);
  ap.assign(n, 0.0);
  residual<double, float>(p.dims, p.diagonal.data(), x.data(), p.rhs.data(), r.data());
  double rnorm = std::sqrt(dot(r, r));
  result.relative_residual = rnorm / bnorm;
  if (result.relative_residual <= options.relative_tolerance) {
    result.converged = true;
    return result;
  }
  precondition(r, z);
  q = z;
  double rz = dot(r, z);
  for (int it = 1; it <= options.max_iterations; ++it) {
    if (options.interrupted && options.interrupted()) {
      result.interrupted = true;
      break;
    }
    residual<double, float>(p.dims, p.diagonal.data(), q.data(), nullptr, ap.data());
    const double qaq = dot(q, ap);
    if (!(qaq > 0) || !std::isfinite(qaq)) break;  // lost positive definiteness: report non-convergence
    const double alpha = rz / qaq;
    for_chunks(n, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        x[i] += alpha * q[i];
        r[i] -= alpha * ap[i];
      }
    });
    rnorm = std::sqrt(dot(r, r));
    result.iterations = it;
    result.relative_residual = rnorm / bnorm;
    if (result.relative_residual <= options.relative_tolerance) {
      result.converged = true;
      break;
    }
    precondition(r, z);
    const double rz_new = dot(r, z);
    const double beta = rz_new / rz;
    rz = rz_new;
    for_chunks(n, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) q[i] = z[i] + beta * q[i];
    });
  }
  return result;
}

}  // namespace foliate
