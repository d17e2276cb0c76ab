#include "backend_flags.hpp"

#include <map>
#include <string>

namespace foliate::cli {

void add_flow_flags(CLI::App& cmd, FoliationOptions& o) {
  cmd.add_option("--dtau", o.flow.dtau, "Time step of the flow (paper, Section 3.1)")->capture_default_str();
  cmd.add_option("--alpha", o.flow.alpha,
                 "Requested move per step of the free surface point closest to the source, as a fraction of its distance (Section 3.1)")
      ->capture_default_str();
  cmd.add_option("--sphericity", o.flow.sphericity_tolerance,
                 "Stop when the free surface's (r_max - r_min) / r_mean about the source is at most this")
      ->capture_default_str();
  cmd.add_option("--max-steps", o.flow.max_steps, "Stop after this many steps (reported as not converged)")
      ->capture_default_str();
  cmd.add_option("--time-budget", o.flow.time_budget_s, "Stop the flow after this many seconds (0: no limit)")
      ->capture_default_str();
  cmd.add_option("--max-moment-drift", o.flow.max_moment_drift,
                 "A round last front counts as converged only if the first-moment drift stayed within this")
      ->capture_default_str();
  cmd.add_option("--max-volume-error", o.flow.max_volume_error,
                 "... and the volume law's relative error within this")
      ->capture_default_str();
  cmd.add_option("--margin", o.frame.margin,
                 "Normalization scale = margin * max distance from the injection point to the input (> 1)")
      ->capture_default_str();
  cmd.add_flag("--no-self-intersection-check", [&o](std::int64_t) { o.validation.check_self_intersections = false; },
               "Skip the self-intersection test of the input (a self-intersecting input then runs at your risk)");
  cmd.add_flag("--no-flatten-folds", [&o](std::int64_t) { o.validation.flatten_folds = false; },
               "Keep the input's flaps folded into the solid as given (the first leaves may then cross it there)");
}

}  // namespace foliate::cli

namespace foliate::cli {

namespace {

/// Adds one flag per entry of a backend's option table (flow/option_table.hpp), with its default.
struct FlagAdder {
  CLI::App& cmd;
  const char* group;
  template <class T>
  void operator()(const OptionSpec& spec, T& value) const {
    cmd.add_option(spec.flag, value, spec.help)->capture_default_str()->group(group);
  }
  template <class E>
  void operator()(const OptionSpec& spec, E& value, const OptionChoices<E>& choices) const {
    std::map<std::string, E> names;
    std::string current;
    for (const auto& [name, e] : choices) {
      names[name] = e;
      if (e == value) current = name;
    }
    cmd.add_option(spec.flag, value, spec.help)
        ->transform(CLI::CheckedTransformer(names))
        ->default_str(current)
        ->group(group);
  }
};

}  // namespace

void add_backend_flags(CLI::App& cmd, FoliationOptions& o) {
  visit_options(o.fem, FlagAdder{cmd, "FEM backend (docs/fem.md)"});
  visit_options(o.levelset, FlagAdder{cmd, "Level-set backend (docs/levelset.md)"});
}

}  // namespace foliate::cli
