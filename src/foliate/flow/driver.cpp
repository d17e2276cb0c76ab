#include "foliate/flow/driver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <new>

#include "foliate/core/errors.hpp"
#include "foliate/flow/checkpoint.hpp"
#include "foliate/inversion/inversion.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/metrics/moments.hpp"
#include "foliate/metrics/shape.hpp"

namespace foliate {
namespace {

/// Tries of one step after the first that the step control may take back (each scales Q down by at least
/// 0.8; a fold by 4); the last try is kept, or its StepRejected ends the run.
constexpr int kMaxRetries = 6;

FlowStep measure(int step, double time, double q, double injected, SurfaceMesh surface) {
  FlowStep s;
  s.step = step;
  s.time = time;
  s.injection_rate = q;
  s.injected_volume = injected;
  s.inverted_volume = enclosed_volume(surface);
  s.original_volume = enclosed_volume(invert_mesh(surface));
  const RadialExtent r = radial_extent(surface, Vec3::Zero());
  s.rho = r.min;
  s.sphericity = r.deviation();
  s.surface = std::move(surface);
  return s;
}

void check_options(const FlowOptions& o) { check_option_table("flow", o); }

/// FlowResult's invariants, from its steps.
void measure_invariants(FlowResult& r) {
  const FlowStep& first = r.steps.front();
  const FlowStep& last = r.steps.back();
  const VolumeMoments m0 = volume_moments(first.surface);
  for (const FlowStep& s : r.steps) {
    const VolumeMoments m = volume_moments(s.surface);
    r.moment_drift = std::max(r.moment_drift, first_moment_drift(m0, m));
    r.quadratic_moment_drift = std::max(r.quadratic_moment_drift, quadratic_moment_drift(m0, m));
  }
  if (last.injected_volume > 0) {
    r.volume_error =
        std::abs((last.inverted_volume - first.inverted_volume) - last.injected_volume) / last.injected_volume;
  }
}

/// The checks a round last front must pass to count as converged (FlowOptions::max_moment_drift, ...):
/// StopReason::Sphericity when all hold, else the first that fails, with a message saying by how much.
StopReason check_converged(const FlowResult& r, const FlowOptions& o, std::string& why) {
  const SurfaceMesh& last = r.steps.back().surface;
  const int g = genus(last), c = edge_connected_components(last);
  if (c != 1) {
    why = "the last front is round but has " + std::to_string(c) + " components";
    return StopReason::Components;
  }
  if (g != 0) {
    why = "the last front is round but has genus " + std::to_string(g);
    return StopReason::Genus;
  }
  if (!(r.moment_drift <= o.max_moment_drift)) {
    why = "the last front is round but the first-moment drift reached " + std::to_string(r.moment_drift) +
          " (bound " + std::to_string(o.max_moment_drift) + ")";
    return StopReason::MomentDrift;
  }
  if (!(r.volume_error <= o.max_volume_error)) {
    why = "the last front is round but the volume law is off by " + std::to_string(r.volume_error) + " (bound " +
          std::to_string(o.max_volume_error) + ")";
    return StopReason::VolumeLaw;
  }
  return StopReason::Sphericity;
}

}  // namespace

double sphere_injection_rate(double rho, double alpha, double dtau) {
  return 4.0 * M_PI * (std::pow(1.0 + alpha, 3) - 1.0) * rho * rho * rho / (3.0 * dtau);
}

std::string to_string(StopReason reason) {
  // In the enumeration's order.
  static const char* const names[] = {"",           "sphericity", "max_steps", "time_budget",  "interrupted",
                                      "solver_error", "max_memory", "genus",     "components", "moment_drift",
                                      "volume_law"};
  static_assert(std::size(names) == static_cast<std::size_t>(StopReason::VolumeLaw) + 1, "a name per reason");
  return names[static_cast<int>(reason)];
}

FlowResult run_flow(FlowBackend& backend, const SurfaceMesh& inverted_boundary, const FlowOptions& options,
                    Interrupter& interrupter, const StepCallback& on_step, const FlowCheckpoint& checkpoint) {
  check_options(options);
  const auto begin = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count(); };

  FlowResult result;
  // The driver's state between steps: result.steps in it are moved into result at the end.
  DriverState state;
  const std::string fingerprint =
      checkpoint.dir.empty() ? std::string() : flow_fingerprint(backend, inverted_boundary, options);
  std::size_t stored_steps = 0;  // step surfaces already in checkpoint.dir
  double previous_seconds = 0.0;  // flow_total of the stored run, with checkpoint.resume
  std::string store_error;        // why the state stopped being stored (a full disk): the flow goes on
  auto store = [&] {
    if (checkpoint.dir.empty() || !store_error.empty()) return;
    state.stats.seconds["flow_total"] = previous_seconds + elapsed();
    const auto t0 = std::chrono::steady_clock::now();
    try {
      stored_steps = write_checkpoint(checkpoint.dir, fingerprint, state, backend, stored_steps);
    } catch (const Error& e) {
      store_error = (stored_steps == 0 ? std::string("the flow state could not be stored: ")
                                       : "the flow state is stored up to step " + std::to_string(stored_steps - 1) +
                                             " only, where a resumed run would start: ") +
                    e.what();
    }
    state.stats.add_seconds("checkpoint", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  };
  if (checkpoint.resume) {
    if (checkpoint.dir.empty()) throw UsageError("run_flow: resume needs the state's folder");
    state = read_checkpoint(checkpoint.dir, fingerprint, backend, interrupter);
    stored_steps = state.steps.size();
    previous_seconds = state.stats.seconds["flow_total"];
  }
  std::vector<FlowStep>& steps = state.steps;
  std::vector<std::string>& over_bound = state.over_bound;  // the driver's warnings: steps kept over the bound
  int& rejected = state.rejected;                            // tries taken back by the step control
  try {
    if (!checkpoint.resume) {
      backend.initialize(inverted_boundary, interrupter);
      steps.push_back(measure(0, 0.0, 0.0, 0.0, backend.free_surface()));
      if (on_step) on_step(steps.back());
    }

    // Section 3.1: |Q| follows the sphere law for the current closest distance rho, times a gain that
    // corrects for the domain not being a ball: the gain is scaled by requested / achieved move. The step
    // control caps |Q| where that rule would remove more than max_step_volume of the input in one step.
    const double volume0 = steps.front().original_volume;
    double& gain = state.gain;
    double& q_cap = state.q_cap;
    if (!checkpoint.resume) {
      // |Q| predicted to remove 0.8 of the bound. Before any step has measured it, the prediction is that
      // of a ball about the source (the domain the rule assumes), whose inverted volume V grows by
      // V f / (1 - f) when it loses the fraction f: the rule itself removes 1 - (1 + alpha)^-3 of a ball (25 %
      // at alpha 0.1, five times the default bound), and every try taken back costs a whole step (hand.off's
      // level set: 55 of its 303 sub-steps).
      const double f0 = 0.8 * options.max_step_volume;
      const double rho0 = steps.front().rho;
      gain = 1.0;
      q_cap = 4.0 * M_PI * rho0 * rho0 * rho0 / 3.0 * f0 / (1.0 - f0) / options.dtau;
      store();
    }
    while (true) {
      const FlowStep& last = steps.back();
      if (last.sphericity <= options.sphericity_tolerance) {
        result.stop_reason = StopReason::Sphericity;  // converged only if check_converged agrees, below
        break;
      }
      if (last.step >= options.max_steps) {
        result.stop_reason = StopReason::MaxSteps;
        break;
      }
      if (options.time_budget_s > 0 && elapsed() > options.time_budget_s) {
        result.stop_reason = StopReason::TimeBudget;
        break;
      }
      check_interrupt(interrupter, "the flow");
      const double q_rule = gain * sphere_injection_rate(last.rho, options.alpha, options.dtau);
      double q = std::min(q_rule, q_cap);
      const std::size_t surgeries_before = backend.surgeries().size();
      backend.save();
      FlowStep next;
      double tried_removed = 0.0, tried_q = 0.0;  // the last try taken back for its removal, and its |Q|
      for (int attempt = 0;; ++attempt) {
        const bool last_try = attempt == kMaxRetries;
        try {
          backend.advance(-q, options.dtau, interrupter);
        } catch (const StepRejected&) {
          if (last_try) throw;
          // A folded front: the explicit update moved too far for the surface's resolution.
          backend.restore();
          q *= 0.25;
          continue;
        }
        next = measure(last.step + 1, last.time + options.dtau, -q, last.injected_volume + q * options.dtau,
                       backend.free_surface());
        if (!std::isfinite(next.inverted_volume) || next.surface.empty()) {
          throw SolverError("flow: the free surface became empty or non-finite at step " + std::to_string(next.step));
        }
        const double removed = (last.original_volume - next.original_volume) / volume0;
        // Linear in Q to first order (Eqs. 6 to 8 are linear in Q for a given domain).
        const double fit = removed > 0 ? 0.8 * options.max_step_volume / removed : options.max_gain_change;
        if (removed > options.max_step_volume) {
          // A removal that does not follow Q (a coarse grid's jump, a backend's fixed loss) is kept: smaller
          // tries would not bound it. It follows Q when it fell by at least half as much as Q did, in ratio.
          const bool follows_q =
              tried_removed == 0 || std::log(tried_removed / removed) >= 0.5 * std::log(tried_q / q);
          if (follows_q && !last_try) {
            backend.restore();
            tried_removed = removed;
            tried_q = q;
            q *= fit;
            continue;
          }
          over_bound.push_back("step " + std::to_string(next.step) + " removed " + std::to_string(removed) +
                               " of the input's volume after " + std::to_string(attempt) + " retries (bound " +
                               "--max-step-volume " + std::to_string(options.max_step_volume) + ")" +
                               (follows_q ? "" : ": the removal did not shrink with the injection"));
        }
        next.rejected = attempt;
        q_cap = q * fit;
        break;
      }
      rejected += next.rejected;
      const std::vector<SurgeryEvent> all = backend.surgeries();
      next.surgeries.assign(all.begin() + std::ptrdiff_t(std::min(surgeries_before, all.size())), all.end());
      // The gain is the Q the rule's move would have needed, over the sphere law's, by the linear model; its
      // change per step stays within max_gain_change also when the cap, not the rule, set this step's Q.
      const double requested = options.alpha * last.rho;
      const double achieved = next.rho - last.rho;
      const double needed = q / sphere_injection_rate(last.rho, options.alpha, options.dtau) *
                            (achieved > 0 ? requested / achieved : options.max_gain_change);
      gain = std::clamp(needed, gain / options.max_gain_change, gain * options.max_gain_change);
      steps.push_back(std::move(next));
      store();
      if (on_step) on_step(steps.back());
    }
  } catch (const Interrupted& e) {
    result.stop_reason = StopReason::Interrupted;
    result.error = e.what();
  } catch (const SolverError& e) {
    result.stop_reason = StopReason::SolverError;
    result.error = e.what();
  } catch (const std::bad_alloc&) {
    // Whatever failed to allocate was not allocated: the steps so far fit, and so does writing them.
    result.stop_reason = StopReason::MaxMemory;
    result.error = "out of memory: an allocation failed during the flow";
  }
  result.steps = std::move(steps);
  if (result.steps.empty() && !result.error.empty()) {
    // Nothing to keep: the failure happened while setting up, so report it as the error it is.
    if (result.stop_reason == StopReason::Interrupted) throw Interrupted(result.error);
    if (result.stop_reason == StopReason::MaxMemory) throw ResourceError(result.error);
    throw SolverError(result.error);
  }
  result.stats = backend.stats();
  result.stats.add_count("rejected_steps", rejected);
  result.surgeries = backend.surgeries();
  result.warnings = backend.warnings();
  result.warnings.insert(result.warnings.end(), over_bound.begin(), over_bound.end());
  if (!store_error.empty()) result.warnings.push_back(store_error);
  measure_invariants(result);
  if (result.stop_reason == StopReason::Sphericity) {
    std::string why;
    result.stop_reason = check_converged(result, options, why);
    result.converged = result.stop_reason == StopReason::Sphericity;
    if (!why.empty()) result.warnings.push_back("not converged: " + why);
  }
  state.stats.seconds["flow_total"] = previous_seconds + elapsed();
  result.stats.merge(state.stats);
  return result;
}

}  // namespace foliate
