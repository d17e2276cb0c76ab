#pragma once
// The shared flow driver: step loop, adaptive injection rate (paper, Section 3.1), stopping test.
#include <filesystem>
#include <functional>
#include <limits>
#include <type_traits>
#include <string>
#include <vector>

#include "foliate/flow/backend.hpp"
#include "foliate/flow/option_table.hpp"

namespace foliate {

struct FlowOptions {
  /// Time step, paper Section 3.1 (kept constant, as in the paper).
  double dtau = 0.1;
  /// Requested move of the free surface's point closest to the source, as a fraction of its distance
  /// rho, per step (Section 3.1; the paper gives no value). 0.1 gives about 30 to 80 steps on real meshes.
  double alpha = 0.1;
  /// The run has converged when the free surface's sphericity deviation (r_max - r_min) / r_mean about
  /// the source falls to this value.
  double sphericity_tolerance = 0.01;
  /// Hard cap on the number of steps.
  int max_steps = 200;
  /// Wall-clock budget for the flow in seconds; 0 means none.
  double time_budget_s = 0.0;
  /// Bounds of the per-step correction of the injection gain (Section 3.1's "constant factor").
  double max_gain_change = 2.0;
  /// Step control: no step may remove more than this fraction of the input's volume (original coordinates).
  /// Section 3.1's rule sizes Q for the closest point as if the domain were a ball; where the rest of the
  /// front is fast (a body far from a source in a limb), one such step removed 44 % of a shape. A step over
  /// the bound is taken back and redone with Q scaled to land at 0.8 of it, and the next step starts from
  /// the Q so predicted. Leaves chosen by even volume spacing then lie within half of it of their targets:
  /// 0.025 at 0.05, inside the 0.03 that issue 27 asks.
  double max_step_volume = 0.05;
  /// A round last front counts as converged only while the flow kept Richardson's invariants (method notes,
  /// section 3): the largest first-moment drift |m1(t) - m1(0)| / vol(t)^(4/3) over the steps stays within
  /// this, and so does the volume law's error |vol(T) - vol(0) - injected| / injected. Both are 0 for the
  /// exact flow; the converged reference runs of both backends reach at most 0.0102 and 0.0081 (0f10d0c)
  /// (benchmarks/results/reference.json, eight.off FEM and eight.off level set).
  double max_moment_drift = 0.02;
  double max_volume_error = 0.02;
};

/// The flow options' table (flow/option_table.hpp): the CLI's flow flags, their checks and report.json's
/// options.flow.
template <class O, class V>
std::enable_if_t<std::is_same_v<std::remove_const_t<O>, FlowOptions>> visit_options(O& o, V&& v) {
  using R = OptionRange;
  v(OptionSpec{"dtau", "--dtau", "Time step of the flow (paper, Section 3.1)", R::positive()}, o.dtau);
  v(OptionSpec{"alpha", "--alpha",
               "Requested move per step of the free surface point closest to the source, as a fraction of its "
               "distance (Section 3.1)",
               R::open(0, 1)},
    o.alpha);
  v(OptionSpec{"sphericity_tolerance", "--sphericity",
               "Stop when the free surface's (r_max - r_min) / r_mean about the source is at most this",
               R::positive()},
    o.sphericity_tolerance);
  v(OptionSpec{"max_steps", "--max-steps", "Stop after this many steps (reported as not converged)", R::at_least(1)},
    o.max_steps);
  v(OptionSpec{"time_budget_s", "--time-budget", "Stop the flow after this many seconds (0: no limit)",
               R::at_least(0)},
    o.time_budget_s);
  v(OptionSpec{"max_gain_change", "--max-gain-change",
               "Bound of the per-step correction of the injection gain (Section 3.1), above 1",
               R{1, std::numeric_limits<double>::infinity(), true, false}},
    o.max_gain_change);
  v(OptionSpec{"max_step_volume", "--max-step-volume",
               "Step control: the largest fraction of the input's volume one step may remove", R::open(0, 1)},
    o.max_step_volume);
  v(OptionSpec{"max_moment_drift", "--max-moment-drift",
               "A round last front counts as converged only if the first-moment drift stayed within this",
               R::positive()},
    o.max_moment_drift);
  v(OptionSpec{"max_volume_error", "--max-volume-error", "... and the volume law's relative error within this",
               R::positive()},
    o.max_volume_error);
}

/// One state of the flow. Step 0 is the initial boundary.
struct FlowStep {
  int step = 0;
  double time = 0.0;              ///< sum of dtau
  double injection_rate = 0.0;    ///< Q used for the step that produced this state (0 for step 0)
  double injected_volume = 0.0;   ///< integral of |Q| dt since step 0
  double inverted_volume = 0.0;   ///< volume enclosed by `surface`
  double original_volume = 0.0;   ///< volume enclosed by `surface` inverted back (normalized original frame)
  int rejected = 0;               ///< tries of the step that produced this state that were taken back
  double rho = 0.0;               ///< distance from the source to the closest vertex of `surface`
  double sphericity = 0.0;        ///< (r_max - r_min) / r_mean of the vertices about the source
  SurfaceMesh surface;            ///< the free surface, inverted coordinates
  std::vector<SurgeryEvent> surgeries;  ///< topology changes made during the step that produced this state
};

/// Why the flow stopped; report.json writes to_string() of it.
enum class StopReason {
  None,         ///< not stopped yet
  Sphericity,   ///< converged: the free surface is a sphere within FlowOptions::sphericity_tolerance
  MaxSteps,     ///< FlowOptions::max_steps reached
  TimeBudget,   ///< FlowOptions::time_budget_s exceeded
  Interrupted,  ///< the interrupter asked to stop
  SolverError,  ///< a backend stage failed (FlowResult::error says which)
  MaxMemory,    ///< the memory bound was exceeded or an allocation failed (FlowResult::error says how much)
  // The last front is round, but the run is not converged because:
  Genus,        ///< the last front's genus is not 0
  Components,   ///< the last front has more than one connected component
  MomentDrift,  ///< the first-moment drift exceeded FlowOptions::max_moment_drift
  VolumeLaw,    ///< the volume law's error exceeded FlowOptions::max_volume_error
};

/// "sphericity", "max_steps", "time_budget", "interrupted", "solver_error", "max_memory", "genus",
/// "components", "moment_drift", "volume_law" ("" for None).
std::string to_string(StopReason reason);

struct FlowResult {
  std::vector<FlowStep> steps;
  bool converged = false;
  StopReason stop_reason = StopReason::None;
  /// The message of the error that ended the run early ("interrupted", "solver_error", "max_memory"), else empty.
  std::string error;
  Stats stats;  ///< the backend's stage timings plus the driver's own
  std::vector<SurgeryEvent> surgeries;  ///< every topology change of the run (FlowBackend::surgeries)
  std::vector<std::string> warnings;    ///< the backend's (FlowBackend::warnings), then the driver's
  /// Richardson's invariants over the steps (method notes, section 3), all 0 for the exact flow:
  double moment_drift = 0.0;            ///< max over steps of |m1(t) - m1(0)| / vol(t)^(4/3), inverted domain
  double quadratic_moment_drift = 0.0;  ///< the same for the traceless quadratic moments, / vol^(5/3)
  double volume_error = 0.0;            ///< |(vol(T) - vol(0)) - injected| / injected, inverted domain
};

using StepCallback = std::function<void(const FlowStep&)>;

/// Where run_flow stores its state after every step (flow/checkpoint.hpp), and whether it starts from it.
struct FlowCheckpoint {
  std::filesystem::path dir;  ///< empty: the flow stores nothing
  bool resume = false;        ///< continue from the state in `dir` instead of initializing the backend
};

/// Runs the flow from `inverted_boundary` until the stopping test holds: the last front is round and
/// (converged) it has genus 0, one component and the invariants within their bounds, or (not converged)
/// stop_reason names the check that failed and `warnings` says by how much. A solver error, a failed
/// allocation (MaxMemory) or an interruption during a step does not throw: the steps so far are returned with
/// stop_reason set, so the caller can keep the leaves computed so far. The same during the backend's
/// initialization, before step 0, throws the error (std::bad_alloc as ResourceError). Invalid options throw
/// UsageError.
/// With `checkpoint.dir` the state after every step is stored there (flow/checkpoint.hpp); with
/// `checkpoint.resume` the flow continues from the state stored there instead of starting at step 0, and
/// returns every step, the stored ones included. max_steps and time_budget_s are then this call's: the budget
/// counts this call's time alone. Reading the state throws as read_checkpoint does.
FlowResult run_flow(FlowBackend& backend, const SurfaceMesh& inverted_boundary, const FlowOptions& options,
                    Interrupter& interrupter, const StepCallback& on_step = {},
                    const FlowCheckpoint& checkpoint = {});

/// |Q| that moves a sphere of radius rho to (1 + alpha) rho in one step dtau, from R^3 = R0^3 + 3|Q|t/(4 pi).
double sphere_injection_rate(double rho, double alpha, double dtau);

}  // namespace foliate
