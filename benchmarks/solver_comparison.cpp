// The level-set backend's potential solve against OpenVDB's stock tools::poisson (incomplete-Cholesky PCG,
// 7-point staggered stencil) on the same grid and the same Dirichlet treatment, on the inverted embedded
// default shape. docs/levelset.md quotes its table; run build/benchmarks/foliate_solver_comparison --help.
#include <openvdb/tools/PoissonSolver.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "foliate/core/errors.hpp"
#include "foliate/inversion/inversion.hpp"
#include "foliate/levelset/detail/domain.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"

namespace foliate {
namespace {

using detail::DenseDomain;

struct SolverTiming {
  double seconds = 0.0;
  int iterations = 0;
  double relative_residual = 0.0;
  /// max |g - g_ref| / max |g_ref| over the unknowns; g_ref is our solve at a 1e-10 tolerance.
  double relative_error = 0.0;
};

struct PotentialSolverComparison {
  double interior_voxels = 0.0;
  SolverTiming stock;       ///< tools::poisson PCG with incomplete Cholesky, cold start
  SolverTiming ours_cold;   ///< multigrid-preconditioned CG from the boundary data
  SolverTiming ours_warm;   ///< the same, warm-started from the solution on the domain shrunk by one voxel
};

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

double relative_error(const DenseDomain& d, const std::vector<double>& x, const std::vector<double>& ref) {
  double e = 0.0, m = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (d.problem.diagonal[i] > 0) {
      e = std::max(e, std::abs(x[i] - ref[i]));
      m = std::max(m, std::abs(ref[i]));
    }
  return m > 0 ? e / m : 0.0;
}

// The backend's Dirichlet treatment in tools::poisson's boundary-functor form (method notes, section 6).
struct DirichletBoundary {
  const openvdb::FloatGrid* phi;
  double h;
  void operator()(const openvdb::Coord& ijk, const openvdb::Coord& neighbor, double& source, double& diagonal) const {
    const openvdb::FloatGrid::ConstAccessor acc = phi->getConstAccessor();
    const double theta = detail::interface_fraction(acc.getValue(ijk), acc.getValue(neighbor), 1e-3);
    const openvdb::Vec3d q = ijk.asVec3d() + theta * (neighbor.asVec3d() - ijk.asVec3d());
    const double gb = detail::unit_boundary_value(h * Vec3(q[0], q[1], q[2]));
    diagonal -= 1.0 / theta;
    source -= gb / theta;
  }
};

PotentialSolverComparison compare_potential_solvers(const SurfaceMesh& boundary, int resolution, double tolerance) {
  openvdb::initialize();
  Interrupter none;
  detail::VdbInterrupter vdb(none);
  const BoundingBox box = bounding_box(boundary);
  const double h = (box.max - box.min).maxCoeff() / resolution;
  const openvdb::FloatGrid::Ptr grid = detail::mesh_to_sdf(boundary, h, 3.0, 3.0, vdb);
  const DenseDomain d = detail::make_dense_domain(*grid, 1e-3);
  PotentialSolverComparison out;
  for (float v : d.problem.diagonal) out.interior_voxels += v > 0;

  PotentialSolverOptions tight;
  tight.relative_tolerance = 1e-10;
  tight.max_iterations = 1000;
  std::vector<double> ref(d.problem.size(), 0.0);
  // Our solves keep their buffers from solve to solve, as the backend does (the reference solve allocates them).
  SolverWorkspace workspace;
  if (!solve_dirichlet(d.problem, ref, tight, &workspace).converged) {
    throw SolverError("solver comparison: reference failed");
  }

  // Stock: the input tree's active voxels are the unknowns, holding b = 0 (Laplace); the boundary functor
  // adds the interface terms.
  {
    openvdb::DoubleTree input(0.0);
    const auto& dims = d.dims();
    for (int z = 0; z < dims[2]; ++z)
      for (int y = 0; y < dims[1]; ++y)
        for (int x = 0; x < dims[0]; ++x)
          if (d.problem.diagonal[d.problem.cell(x, y, z)] > 0) input.setValueOn(d.origin + openvdb::Coord(x, y, z), 0.0);
    openvdb::math::pcg::State state = openvdb::math::pcg::terminationDefaults<double>();
    state.iterations = 2000;
    state.relativeError = tolerance;
    state.absoluteError = 1e-30;
    openvdb::util::NullInterrupter interrupt;
    const auto begin = std::chrono::steady_clock::now();
    const openvdb::DoubleTree::Ptr solution =
        openvdb::tools::poisson::solveWithBoundaryConditionsAndPreconditioner<
            openvdb::math::pcg::IncompleteCholeskyPreconditioner<openvdb::tools::poisson::LaplacianMatrix>>(
            input, DirichletBoundary{grid.get(), h}, state, interrupt, /*staggered=*/true);
    out.stock.seconds = seconds_since(begin);
    if (!state.success) throw SolverError("solver comparison: tools::poisson did not converge");
    out.stock.iterations = state.iterations;
    out.stock.relative_residual = state.relativeError;
    std::vector<double> x(d.problem.size(), 0.0);
    const openvdb::tree::ValueAccessor<const openvdb::DoubleTree> acc(*solution);
    for (int z = 0; z < dims[2]; ++z)
      for (int y = 0; y < dims[1]; ++y)
        for (int xx = 0; xx < dims[0]; ++xx) {
          const std::size_t i = d.problem.cell(xx, y, z);
          if (d.problem.diagonal[i] > 0) x[i] = acc.getValue(d.origin + openvdb::Coord(xx, y, z));
        }
    out.stock.relative_error = relative_error(d, x, ref);
  }

  PotentialSolverOptions ours;
  ours.relative_tolerance = tolerance;
  auto run_ours = [&](std::vector<double>& x, SolverTiming& t) {
    const auto begin = std::chrono::steady_clock::now();
    const PotentialSolveResult r = solve_dirichlet(d.problem, x, ours, &workspace);
    t.seconds = seconds_since(begin);
    if (!r.converged) throw SolverError("solver comparison: the multigrid solve did not converge");
    t.iterations = r.iterations;
    t.relative_residual = r.relative_residual;
    t.relative_error = relative_error(d, x, ref);
  };
  {
    // Cold: the boundary data 1/(4 pi |x|) as initial guess, as the backend's first step does.
    std::vector<double> x(d.problem.size(), 0.0);
    const auto& dims = d.dims();
    for (int z = 0; z < dims[2]; ++z)
      for (int y = 0; y < dims[1]; ++y)
        for (int xx = 0; xx < dims[0]; ++xx) {
          const Vec3 w = d.world(Vec3(xx, y, z));
          x[d.problem.cell(xx, y, z)] = detail::unit_boundary_value(w.norm() > h ? w : Vec3(h, 0, 0));
        }
    run_ours(x, out.ours_cold);
  }
  {
    // Warm: the previous step of a flow sees a slightly smaller domain; shrink by one voxel and solve there.
    openvdb::FloatGrid::Ptr smaller = grid->deepCopy();
    for (auto it = smaller->tree().beginValueOn(); it; ++it) it.setValue(*it + float(h));
    const DenseDomain ds = detail::make_dense_domain(*smaller, 1e-3);
    std::vector<double> xs(ds.problem.size(), 0.0);
    if (!solve_dirichlet(ds.problem, xs, tight).converged) throw SolverError("solver comparison: warm setup failed");
    std::vector<double> x(d.problem.size(), 0.0);
    const auto& dims = d.dims();
    for (int z = 0; z < dims[2]; ++z)
      for (int y = 0; y < dims[1]; ++y)
        for (int xx = 0; xx < dims[0]; ++xx) {
          const std::size_t i = d.problem.cell(xx, y, z);
          if (!(d.problem.diagonal[i] > 0)) continue;
          const openvdb::Coord c = d.origin + openvdb::Coord(xx, y, z) - ds.origin;
          const auto& sd = ds.dims();
          const bool inside = c.x() >= 0 && c.y() >= 0 && c.z() >= 0 && c.x() < sd[0] && c.y() < sd[1] && c.z() < sd[2];
          const std::size_t j = inside ? ds.problem.cell(c.x(), c.y(), c.z()) : 0;
          x[i] = inside && ds.problem.diagonal[j] > 0 ? xs[j] : detail::unit_boundary_value(d.world(Vec3(xx, y, z)));
        }
    run_ours(x, out.ours_warm);
  }
  return out;
}

}  // namespace
}  // namespace foliate

int main(int argc, char** argv) {
  using namespace foliate;
  CLI::App app{"Times the level-set potential solve against OpenVDB's tools::poisson on the inverted default shape"};
  int resolution = 96;
  double tolerance = 1e-6;
  app.add_option("--resolution", resolution, "Voxels across the inverted domain's largest extent")->capture_default_str();
  app.add_option("--tolerance", tolerance, "Relative residual of the timed solves")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const SurfaceMesh shape = make_default_shape(4);
  const PotentialSolverComparison c = compare_potential_solvers(to_inverted(shape, make_frame(shape, Vec3::Zero())),
                                                                resolution, tolerance);
  std::printf("resolution %d, %.0f unknowns, tolerance %g\n", resolution, c.interior_voxels, tolerance);
  std::printf("| solve | iterations | seconds | relative residual | error |\n| --- | --- | --- | --- | --- |\n");
  const std::pair<const char*, const SolverTiming*> rows[] = {
      {"stock tools::poisson", &c.stock}, {"ours, cold", &c.ours_cold}, {"ours, warm", &c.ours_warm}};
  for (const auto& [name, t] : rows) {
    std::printf("| %s | %d | %.3f | %.2e | %.2e |\n", name, t->iterations, t->seconds, t->relative_residual,
                t->relative_error);
  }
  std::printf("stock / ours (cold): %.2f\n", c.stock.seconds / c.ours_cold.seconds);
  return 0;
}
