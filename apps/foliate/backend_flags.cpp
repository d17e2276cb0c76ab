#include "backend_flags.hpp"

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
  cmd.add_option("--margin", o.frame.margin,
                 "Normalization scale = margin * max distance from the injection point to the input (> 1)")
      ->capture_default_str();
  cmd.add_flag("--no-self-intersection-check", [&o](std::int64_t) { o.validation.check_self_intersections = false; },
               "Skip the self-intersection test of the input (a self-intersecting input then runs at your risk)");
}

}  // namespace foliate::cli
