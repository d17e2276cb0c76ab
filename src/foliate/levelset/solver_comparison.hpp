#pragma once
// Measures the backend's potential solver against OpenVDB's stock tools::poisson (incomplete-Cholesky PCG,
// 7-point staggered stencil) on the same grid and the same Dirichlet treatment: for benchmarks and docs.
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

struct SolverTiming {
  double seconds = 0.0;
  int iterations = 0;
  double relative_residual = 0.0;
  /// max |g - g_ref| / max |g_ref| over the unknowns; g_ref is the stock solve at a 1e-10 tolerance.
  double relative_error = 0.0;
};

struct PotentialSolverComparison {
  double interior_voxels = 0.0;
  SolverTiming stock;       ///< tools::poisson PCG with incomplete Cholesky, cold start
  SolverTiming ours_cold;   ///< multigrid-preconditioned CG from the boundary data
  SolverTiming ours_warm;   ///< the same, warm-started from the solution on the domain shrunk by one voxel
};

/// Builds the domain grid of the closed `inverted_boundary` with `resolution` voxels across its largest
/// extent and times the three solves to the relative residual `tolerance`.
PotentialSolverComparison compare_potential_solvers(const SurfaceMesh& inverted_boundary, int resolution,
                                                    double tolerance = 1e-6);

}  // namespace foliate
