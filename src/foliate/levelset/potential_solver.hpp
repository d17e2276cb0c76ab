#pragma once
// The potential solve of the level-set backend: A g = b on the interior voxels of a dense box, where A is
// the index-unit 7-point negative Laplacian with the symmetric second-order Dirichlet treatment of
// sub-voxel interface points (method notes, section 6: diagonal += 1/theta, rhs += g_b/theta for each
// neighbour across the interface). Solved by conjugate gradients preconditioned with one geometric
// multigrid V-cycle (cell-centred coarsening by 2, trilinear prolongation, full-weighting restriction,
// damped Jacobi smoothing), matrix-free. No OpenVDB types: the backend copies its grid into the box.
#include <array>
#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

namespace foliate {

/// One Dirichlet problem on a dense box of nx * ny * nz cells, x fastest. A cell is an unknown when its
/// diagonal is positive; unknowns never touch the outermost layer of the box. Neighbouring unknowns couple
/// with -1; the diagonal already holds (number of unknown neighbours) + sum of 1/theta over interface
/// crossings, and the right-hand side the matching sum of g_b / theta.
struct DirichletProblem {
  std::array<int, 3> dims{0, 0, 0};
  std::vector<float> diagonal;  ///< per cell; 0 marks a cell that is not an unknown
  std::vector<double> rhs;      ///< per cell; 0 off the unknowns
  /// The outermost layer carries a Robin condition close to Neumann (original coordinates' far field),
  /// not Dirichlet 0: the multigrid's coarse operators then leave out the couplings across it.
  bool open_boundary = false;

  std::size_t cell(int x, int y, int z) const {
    return static_cast<std::size_t>(x) + static_cast<std::size_t>(dims[0]) *
                                             (static_cast<std::size_t>(y) + static_cast<std::size_t>(dims[1]) * z);
  }
  std::size_t size() const { return static_cast<std::size_t>(dims[0]) * dims[1] * dims[2]; }
  /// Resizes to `d` cells, all zero (no unknowns).
  void reset(const std::array<int, 3>& d);
};

struct PotentialSolverOptions {
  /// Stop when ||b - A x|| <= relative_tolerance * ||b|| (Euclidean norms over the unknowns).
  double relative_tolerance = 1e-6;
  /// Conjugate-gradient iterations before giving up (the caller throws SolverError).
  int max_iterations = 500;
  /// Use the multigrid V-cycle as preconditioner; false gives Jacobi-preconditioned CG (for comparisons).
  bool multigrid = true;
  /// Damped-Jacobi sweeps before and after each coarse correction.
  int smoothing_sweeps = 2;
  /// Polled once per iteration; returning true stops the solve unconverged with `interrupted` set (a solve
  /// on the original grid's box of millions of cells takes seconds).
  std::function<bool()> interrupted;
};

struct PotentialSolveResult {
  int iterations = 0;
  double relative_residual = 0.0;  ///< ||b - A x|| / ||b|| at exit (0 when b = 0)
  bool converged = false;
  int levels = 0;                  ///< multigrid levels used, the fine one included
  bool interrupted = false;        ///< stopped by PotentialSolverOptions::interrupted
};

/// The solver's buffers (multigrid levels, conjugate-gradient vectors), kept between solves: a backend solves
/// hundreds of boxes of millions of cells, and allocating and zeroing fresh buffers for each took a quarter
/// of a run's time (hand.off, perf, bdecb16). Not thread-safe: one solve at a time per workspace.
class SolverWorkspace {
 public:
  SolverWorkspace();
  ~SolverWorkspace();

  struct Buffers;
  Buffers& buffers() { return *buffers_; }

 private:
  std::unique_ptr<Buffers> buffers_;
};

/// Solves `problem` in place of `x` (size problem.size()); `x` is the initial guess (warm start). Values
/// off the unknowns are set to 0. `workspace` (optional) keeps the buffers for the next solve.
PotentialSolveResult solve_dirichlet(const DirichletProblem& problem, std::vector<double>& x,
                                     const PotentialSolverOptions& options = {},
                                     SolverWorkspace* workspace = nullptr);

/// y = A x over the whole box (0 off the unknowns); for tests and residual checks.
void apply_dirichlet_operator(const DirichletProblem& problem, const std::vector<double>& x, std::vector<double>& y);

}  // namespace foliate
