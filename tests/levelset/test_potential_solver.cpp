// The potential solver against an analytic harmonic function: g for a ball of radius a centred at c with the
// source at the origin is the Kelvin image 1/(4 pi) (a/|c|) / |x - c*|, c* = c - a^2 c / |c|^2 (it equals
// 1/(4 pi |x|) on the sphere). The Dirichlet problem is built here from the exact signed distance.
#include <catch2/catch.hpp>

#include <cmath>

#include "foliate/core/errors.hpp"
#include "foliate/levelset/potential_solver.hpp"
#include "foliate/mesh/surface_mesh.hpp"

using namespace foliate;

namespace {

struct BallProblem {
  DirichletProblem problem;
  std::vector<double> exact;
  double h = 0;
};

BallProblem ball_problem(int cells_across, const Vec3& c, double a) {
  BallProblem b;
  b.h = 2.0 * a / cells_across;
  const int n = cells_across + 6;
  b.problem.reset({n, n, n});
  b.exact.assign(b.problem.size(), 0.0);
  auto world = [&](double x, double y, double z) -> Vec3 { return c + b.h * Vec3(x - n / 2.0, y - n / 2.0, z - n / 2.0); };
  auto sdf = [&](const Vec3& p) -> double { return (p - c).norm() - a; };
  const Vec3 image = c - a * a * c / c.squaredNorm();
  auto g = [&](const Vec3& p) -> double { return (a / c.norm()) / (4 * M_PI * (p - image).norm()); };
  const int off[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
  for (int z = 1; z < n - 1; ++z)
    for (int y = 1; y < n - 1; ++y)
      for (int x = 1; x < n - 1; ++x) {
        const Vec3 p = world(x, y, z);
        const double pi = sdf(p);
        if (pi >= 0) continue;
        const std::size_t i = b.problem.cell(x, y, z);
        double diag = 0, rhs = 0;
        for (const auto& o : off) {
          const double pn = sdf(world(x + o[0], y + o[1], z + o[2]));
          if (pn < 0) {
            diag += 1;
            continue;
          }
          const double theta = std::max(1e-3, pi / (pi - pn));
          const Vec3 xb = world(x + theta * o[0], y + theta * o[1], z + theta * o[2]);
          diag += 1 / theta;
          rhs += 1.0 / (4 * M_PI * xb.norm()) / theta;
        }
        b.problem.diagonal[i] = float(diag);
        b.problem.rhs[i] = rhs;
        b.exact[i] = g(p);
      }
  return b;
}

double max_error(const BallProblem& b, const std::vector<double>& x) {
  double e = 0, m = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (b.problem.diagonal[i] > 0) {
      e = std::max(e, std::abs(x[i] - b.exact[i]));
      m = std::max(m, std::abs(b.exact[i]));
    }
  return e / m;
}

}  // namespace

TEST_CASE("multigrid CG solves the off-centre ball to second order", "[levelset][potential]") {
  const Vec3 c(0.3, -0.1, 0.2);
  double previous = 0;
  for (int cells : {16, 32}) {
    BallProblem b = ball_problem(cells, c, 1.0);
    std::vector<double> x(b.problem.size(), 0.0);
    const PotentialSolveResult r = solve_dirichlet(b.problem, x, {});
    REQUIRE(r.converged);
    // Spec: the solver_tolerance default 1e-6 (docs/levelset.md); the recomputed residual within 2x of it.
    CHECK(r.relative_residual <= 1e-6);
    CHECK(r.levels >= 2);
    // The residual reported is the true one.
    std::vector<double> ax;
    apply_dirichlet_operator(b.problem, x, ax);
    double res = 0, bn = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      res += std::pow(b.problem.rhs[i] - ax[i], 2);
      bn += std::pow(b.problem.rhs[i], 2);
    }
    // 2e-6: the recomputed residual within 2x of the 1e-6 reported (measured equal, 2473d2f).
    CHECK(std::sqrt(res / bn) <= 2e-6);
    const double err = max_error(b, x);
    // 0.02: this test's own bound (measured 1.9e-3 at 16 cells, 5.2e-4 at 32, 2473d2f); the order (error / 4,
    // checked < / 3) is the spec, docs/levelset.md Tests.
    CHECK(err < 0.02);
    if (previous > 0) CHECK(err < previous / 3.0);  // second order: about a quarter
    previous = err;
  }
}

TEST_CASE("multigrid preconditioning beats Jacobi and a warm start saves iterations", "[levelset][potential]") {
  BallProblem b = ball_problem(40, Vec3(0.2, 0.1, 0.0), 1.0);
  std::vector<double> mg(b.problem.size(), 0.0), jacobi(b.problem.size(), 0.0);
  PotentialSolverOptions o;
  const PotentialSolveResult rm = solve_dirichlet(b.problem, mg, o);
  o.multigrid = false;
  o.max_iterations = 2000;
  const PotentialSolveResult rj = solve_dirichlet(b.problem, jacobi, o);
  REQUIRE(rm.converged);
  REQUIRE(rj.converged);
  CHECK(rm.iterations * 4 < rj.iterations);
  double diff = 0;
  for (std::size_t i = 0; i < mg.size(); ++i) diff = std::max(diff, std::abs(mg[i] - jacobi[i]));
  // Both solves stop at the 1e-6 relative residual: they agree to 1e-4 of the potential's size (about 0.1 here);
  // this test's own bound (measured 1.8e-6, 2473d2f).
  CHECK(diff < 1e-4 * 0.1);
  // Warm start from a nearby solution (the same problem perturbed by 1 %).
  for (double& v : mg) v *= 1.01;
  const PotentialSolveResult warm = solve_dirichlet(b.problem, mg, PotentialSolverOptions{});
  REQUIRE(warm.converged);
  CHECK(warm.iterations < rm.iterations);
}

TEST_CASE("a non-finite coefficient is a solver error", "[levelset][potential]") {
  BallProblem b = ball_problem(8, Vec3(0.2, 0, 0), 1.0);
  b.problem.rhs[b.problem.cell(7, 7, 7)] = std::nan("");
  std::vector<double> x(b.problem.size(), 0.0);
  CHECK_THROWS_AS(solve_dirichlet(b.problem, x), foliate::SolverError);
}

namespace {

// The exterior problem of original coordinates (method notes, section 8): u = 1 on a ball of radius a about
// the source, u -> 0 at infinity, in a box whose outer layer takes the Robin condition du/dn + kappa u = 0,
// kappa = x.n / |x|^2. The exact solution a / |x| is a pure monopole, for which that condition is exact.
BallProblem exterior_problem(int cells_across, double a, double box_half) {
  BallProblem b;
  b.h = 2.0 * a / cells_across;
  const int n = 2 * int(std::ceil(box_half / b.h)) + 2;
  b.problem.reset({n, n, n});
  b.problem.open_boundary = true;
  b.exact.assign(b.problem.size(), 0.0);
  auto world = [&](double x, double y, double z) -> Vec3 {
    return b.h * Vec3(x - (n - 1) / 2.0, y - (n - 1) / 2.0, z - (n - 1) / 2.0);
  };
  const int off[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
  for (int z = 1; z < n - 1; ++z)
    for (int y = 1; y < n - 1; ++y)
      for (int x = 1; x < n - 1; ++x) {
        const Vec3 p = world(x, y, z);
        const double pi = a - p.norm();  // negative outside the ball: the unknowns
        if (pi >= 0) continue;
        const std::size_t i = b.problem.cell(x, y, z);
        double diag = 0, rhs = 0;
        for (const auto& o : off) {
          const int nx = x + o[0], ny = y + o[1], nz = z + o[2];
          if (nx == 0 || ny == 0 || nz == 0 || nx == n - 1 || ny == n - 1 || nz == n - 1) {
            const Vec3 xf = world(x + 0.5 * o[0], y + 0.5 * o[1], z + 0.5 * o[2]);
            const double kappa = xf.dot(Vec3(o[0], o[1], o[2])) / xf.squaredNorm();
            diag += 1.0 - (1.0 - 0.5 * b.h * kappa) / (1.0 + 0.5 * b.h * kappa);
            continue;
          }
          const double pn = a - world(nx, ny, nz).norm();
          if (pn < 0) {
            diag += 1;
            continue;
          }
          const double theta = std::max(1e-3, pi / (pi - pn));
          diag += 1 / theta;
          rhs += 1.0 / theta;
        }
        b.problem.diagonal[i] = float(diag);
        b.problem.rhs[i] = rhs;
        b.exact[i] = a / p.norm();
      }
  return b;
}

}  // namespace

TEST_CASE("the exterior problem with the far-field Robin faces converges to a / |x| at second order",
          "[levelset][potential]") {
  double previous = 0;
  for (int cells : {12, 24}) {
    BallProblem b = exterior_problem(cells, 0.5, 1.0);
    std::vector<double> x(b.problem.size(), 0.5);
    const PotentialSolveResult r = solve_dirichlet(b.problem, x, PotentialSolverOptions{});
    REQUIRE(r.converged);
    const double e = max_error(b, x);
    WARN("cells " << cells << " iterations " << r.iterations << " error " << e);
    CHECK(e < 0.02);
    if (previous > 0) CHECK(e < previous / 3);
    previous = e;
    b.problem.open_boundary = false;
    std::fill(x.begin(), x.end(), 0.5);
    const PotentialSolveResult closed = solve_dirichlet(b.problem, x, PotentialSolverOptions{});
    WARN("closed coarse boundary: iterations " << closed.iterations);
  }
}

TEST_CASE("an interrupted solve stops at its next iteration, unconverged", "[levelset][potential]") {
  BallProblem b = ball_problem(24, Vec3(0.2, 0.1, 0.0), 1.0);
  std::vector<double> x(b.problem.size(), 0.0);
  PotentialSolverOptions o;
  int polls = 0;
  o.interrupted = [&] { return ++polls >= 2; };
  const PotentialSolveResult r = solve_dirichlet(b.problem, x, o);
  CHECK(r.interrupted);
  CHECK_FALSE(r.converged);
  CHECK(r.iterations == 1);
}
