// Stored flow states (flow/checkpoint.hpp) with the analytic backend: a flow stopped at any step and resumed
// in a new backend ends with exactly the steps of an uninterrupted one; a corrupt or foreign state is refused.
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "foliate/core/errors.hpp"
#include "foliate/flow/checkpoint.hpp"
#include "foliate/flow/driver.hpp"
#include "foliate/mesh/shapes.hpp"
#include "analytic_backend.hpp"
#include "test_support.hpp"

using namespace foliate;
using foliate::test::AnalyticBackend;
using foliate::test::CountingInterrupter;
namespace fs = std::filesystem;

namespace {

// Not round for several steps: a sphere would be converged at step 0.
const Vec3 kEccentric(0.3, -0.1, -0.2);

fs::path fresh_folder(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("foliate_checkpoint_" + name + std::to_string(std::random_device{}()));
  fs::remove_all(p);
  return p;
}

void require_same_steps(const FlowResult& a, const FlowResult& b) {
  REQUIRE(a.steps.size() == b.steps.size());
  for (std::size_t k = 0; k < a.steps.size(); ++k) {
    const FlowStep &s = a.steps[k], &t = b.steps[k];
    CHECK(s.step == t.step);
    CHECK(s.time == t.time);
    CHECK(s.injection_rate == t.injection_rate);
    CHECK(s.injected_volume == t.injected_volume);
    CHECK(s.inverted_volume == t.inverted_volume);
    CHECK(s.rho == t.rho);
    REQUIRE(s.surface.vertices.size() == t.surface.vertices.size());
    for (std::size_t v = 0; v < s.surface.vertices.size(); ++v) REQUIRE(s.surface.vertices[v] == t.surface.vertices[v]);
  }
  CHECK(a.stop_reason == b.stop_reason);
  CHECK(a.converged == b.converged);
  CHECK(a.moment_drift == b.moment_drift);
  CHECK(a.volume_error == b.volume_error);
}

}  // namespace

TEST_CASE("a flow resumed from a stored step ends with the steps of an uninterrupted one", "[flow][checkpoint]") {
  const Vec3 e = kEccentric;
  const SurfaceMesh start = make_sphere(1.0, 3);
  FlowOptions o;
  Interrupter none;
  AnalyticBackend whole(e);
  const FlowResult uninterrupted = run_flow(whole, start, o, none);
  REQUIRE(uninterrupted.converged);
  REQUIRE(uninterrupted.steps.size() > 6);

  SECTION("stopped by max_steps") {
    for (int stop : {1, 3, int(uninterrupted.steps.size()) - 2}) {
      const fs::path dir = fresh_folder("steps");
      FlowOptions first = o;
      first.max_steps = stop;
      AnalyticBackend a(e);
      const FlowResult part = run_flow(a, start, first, none, {}, {dir, false});
      REQUIRE(part.stop_reason == StopReason::MaxSteps);
      REQUIRE(int(part.steps.size()) == stop + 1);
      // One consistent state: every step's surface, and the backend state of the last step alone.
      int backend_states = 0;
      for (const auto& f : fs::directory_iterator(dir)) backend_states += f.path().filename().string().rfind("backend_", 0) == 0;
      CHECK(backend_states == 1);
      char last[32];
      std::snprintf(last, sizeof last, "step_%04d.mesh", stop);
      CHECK(fs::exists(dir / last));

      AnalyticBackend b(e);  // a new process: nothing but the stored state
      const FlowResult resumed = run_flow(b, start, o, none, {}, {dir, true});
      require_same_steps(uninterrupted, resumed);
      CHECK(resumed.stats.counts.at("advance") == uninterrupted.stats.counts.at("advance"));
      CHECK(resumed.stats.seconds.at("flow_total") >= part.stats.seconds.at("flow_total"));
      fs::remove_all(dir);
    }
  }
  SECTION("interrupted in the middle of a step, then resumed twice") {
    const fs::path dir = fresh_folder("interrupt");
    AnalyticBackend a(e);
    CountingInterrupter stop(5);  // as a Ctrl-C in the middle of a step would
    const FlowResult part = run_flow(a, start, o, stop, {}, {dir, false});
    REQUIRE(part.stop_reason == StopReason::Interrupted);
    AnalyticBackend b(e);
    CountingInterrupter again(long(part.steps.size()) + 5);  // reading polls once per stored step
    const FlowResult more = run_flow(b, start, o, again, {}, {dir, true});
    REQUIRE(more.stop_reason == StopReason::Interrupted);
    REQUIRE(more.steps.size() > part.steps.size());
    AnalyticBackend c(e);
    require_same_steps(uninterrupted, run_flow(c, start, o, none, {}, {dir, true}));
    fs::remove_all(dir);
  }
}

TEST_CASE("a missing, corrupt or foreign flow state is refused", "[flow][checkpoint]") {
  const SurfaceMesh start = make_sphere(1.0, 3);
  Interrupter none;
  FlowOptions o;
  o.max_steps = 2;
  const fs::path dir = fresh_folder("refused");
  {
    AnalyticBackend a(kEccentric);
    REQUIRE(run_flow(a, start, o, none, {}, {dir, false}).steps.size() == 3);
  }
  auto resume = [&](const FlowOptions& options, const SurfaceMesh& boundary, const fs::path& from) {
    AnalyticBackend b(kEccentric);
    return run_flow(b, boundary, options, none, {}, {from, true});
  };
  SECTION("no state") { REQUIRE_THROWS_AS(resume(o, start, dir / "nothing"), InputUnreadable); }
  SECTION("other options or another input") {
    FlowOptions other = o;
    other.alpha = 0.2;
    REQUIRE_THROWS_AS(resume(other, start, dir), UsageError);
    REQUIRE_THROWS_AS(resume(o, make_sphere(1.01, 3), dir), UsageError);
    FlowOptions longer = o;  // the limits are the resumed call's own
    longer.max_steps = 5;
    longer.time_budget_s = 100;
    CHECK(resume(longer, start, dir).steps.size() == 6);
  }
  SECTION("a truncated file") {
    for (const char* name : {"flow.state", "backend_0002.state", "step_0001.mesh"}) {
      const fs::path copy = fresh_folder("truncated");
      fs::copy(dir, copy);
      const auto size = fs::file_size(copy / name);
      fs::resize_file(copy / name, size / 2);
      CHECK_THROWS_AS(resume(o, start, copy), InvalidInput);
      fs::resize_file(copy / name, 0);
      CHECK_THROWS_AS(resume(o, start, copy), InvalidInput);
      fs::remove_all(copy);
    }
  }
  fs::remove_all(dir);
}

TEST_CASE("a state that cannot be written leaves the flow running, with a warning", "[flow][checkpoint]") {
  const fs::path file = fresh_folder("file");
  std::ofstream(file) << "not a folder";
  FlowOptions o;
  o.max_steps = 3;
  Interrupter none;
  AnalyticBackend a(kEccentric);
  const FlowResult r = run_flow(a, make_sphere(1.0, 3), o, none, {}, {file / "state", false});
  CHECK(r.steps.size() == 4);
  REQUIRE(r.warnings.size() == 1);
  CHECK(r.warnings[0].find("could not be stored") != std::string::npos);
  fs::remove(file);
}
