// Micro-benchmarks of the hot kernels through the public stage interfaces: each backend's discretization of
// the inverted domain (FEM: tet meshing; level set: the narrow-band grid), one flow step (FEM: potential
// solve, velocity transfer, surface evolution; level set: potential solve, extension, advection), the
// isotropic remesher, and the metrics the reports compute. Every flow benchmark also reports the backend's
// own stage seconds per iteration as counters, so one run shows which kernel inside a step dominates.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <limits>

#include "foliate/flow/driver.hpp"
#include "foliate/inversion/inversion.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/metrics/distance.hpp"
#include "foliate/metrics/nesting.hpp"
#include "foliate/pipeline/foliation.hpp"
#include "foliate/remesh/remesh.hpp"

namespace {

using namespace foliate;

const char* const kBackends[] = {"fem", "levelset"};

/// The embedded default shape in the inverted domain, source at its centre (what the CLI runs by default).
const SurfaceMesh& inverted_default() {
  static const SurfaceMesh inverted = [] {
    const SurfaceMesh shape = make_default_shape(4);
    return to_inverted(shape, make_frame(shape, Vec3::Zero()));
  }();
  return inverted;
}

/// Q for the default controller's first step: the closest point moves by alpha * rho (Section 3.1).
double first_step_rate(const SurfaceMesh& inverted, const FlowOptions& flow) {
  double rho = std::numeric_limits<double>::infinity();
  for (const Vec3& v : inverted.vertices) rho = std::min(rho, v.norm());
  return -sphere_injection_rate(rho, flow.alpha, flow.dtau);
}

void report_stages(benchmark::State& state, const Stats& stats) {
  for (const auto& [stage, seconds] : stats.seconds) {
    state.counters[stage + "_s"] = benchmark::Counter(seconds, benchmark::Counter::kAvgIterations);
  }
}

void BM_backend_initialize(benchmark::State& state) {
  const std::string name = kBackends[state.range(0)];
  state.SetLabel(name);
  FoliationOptions options;
  Interrupter none;
  Stats total;
  for (auto _ : state) {
    auto backend = make_backend(name, options);
    backend->initialize(inverted_default(), none);
    benchmark::ClobberMemory();
    state.PauseTiming();
    total.merge(backend->stats());
    state.ResumeTiming();
  }
  report_stages(state, total);
}
BENCHMARK(BM_backend_initialize)->DenseRange(0, 1)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_backend_step(benchmark::State& state) {
  const std::string name = kBackends[state.range(0)];
  state.SetLabel(name);
  FoliationOptions options;
  Interrupter none;
  const double q = first_step_rate(inverted_default(), options.flow);
  Stats total;
  for (auto _ : state) {
    state.PauseTiming();
    auto backend = make_backend(name, options);
    backend->initialize(inverted_default(), none);
    const Stats before = backend->stats();
    state.ResumeTiming();
    backend->advance(q, options.flow.dtau, none);
    state.PauseTiming();
    // Only the step's share of the backend's stage seconds.
    Stats step = backend->stats();
    for (const auto& [stage, s] : before.seconds) step.seconds[stage] -= s;
    total.merge(step);
    state.ResumeTiming();
  }
  report_stages(state, total);
}
BENCHMARK(BM_backend_step)->DenseRange(0, 1)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_isotropic_remesh(benchmark::State& state) {
  const SurfaceMesh mesh = make_default_shape(5);
  RemeshOptions r;
  r.target_edge_length = mean_edge_length(mesh) * 0.5 * double(state.range(0));
  for (auto _ : state) {
    SurfaceMesh out = isotropic_remesh(mesh, r);
    benchmark::DoNotOptimize(out.faces.data());
    state.counters["faces"] = double(out.faces.size());
  }
}
BENCHMARK(BM_isotropic_remesh)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_nesting_check(benchmark::State& state) {
  const SurfaceMesh outer = make_default_shape(5);
  SurfaceMesh inner = outer;
  for (Vec3& v : inner.vertices) v *= 0.9;
  for (auto _ : state) benchmark::DoNotOptimize(check_nesting(outer, inner).nested());
}
BENCHMARK(BM_nesting_check)->Unit(benchmark::kMillisecond);

void BM_surface_distance(benchmark::State& state) {
  const SurfaceMesh a = make_default_shape(5);
  const SurfaceMesh b = make_sphere(0.5, 5, Vec3(0.02, 0, 0));
  for (auto _ : state) benchmark::DoNotOptimize(surface_distance(a, b).hausdorff);
}
BENCHMARK(BM_surface_distance)->Unit(benchmark::kMillisecond);

}  // namespace
