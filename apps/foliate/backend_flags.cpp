#include "backend_flags.hpp"

#include <tbb/global_control.h>

#include <map>
#include <memory>
#include <string>

namespace foliate::cli {

namespace {

/// Adds one flag per entry of an option table (flow/option_table.hpp), with its default, under `group`.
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

void add_flow_flags(CLI::App& cmd, FoliationOptions& o) {
  visit_options(o.flow, FlagAdder{cmd, "Flow (docs/cli.md)"});
  cmd.add_option("--margin", o.frame.margin,
                 "Normalization scale = margin * max distance from the injection point to the input (> 1)")
      ->capture_default_str();
  cmd.add_flag("--no-self-intersection-check", [&o](std::int64_t) { o.validation.check_self_intersections = false; },
               "Skip the self-intersection test of the input (a self-intersecting input then runs at your risk)");
  cmd.add_flag("--no-flatten-folds", [&o](std::int64_t) { o.validation.flatten_folds = false; },
               "Keep the input's flaps folded into the solid as given (the first leaves may then cross it there)");
  cmd.add_flag("--repair", o.repair.enabled,
               "Make an input that validation rejects valid: fill its holes, autorefine its self-intersections and keep "
               "its largest-volume component, or else wrap it (CGAL alpha wrap); the repaired mesh is foliated and "
               "report.json's input_repair gives the method and the Hausdorff distance to the input (default: reject, "
               "exit 65)");
  // One limit for the process: the level set's OpenVDB tools and solver and CGAL's parallel parts all run on
  // TBB's pool. A cluster job sets it to its allocation instead of the node's core count.
  cmd.add_option_function<int>(
         "--threads",
         [](const int& n) {
           static std::unique_ptr<tbb::global_control> limit;
           limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                         std::size_t(n));
         },
         "Worker threads (TBB) for the run; default: every core of the machine")
      ->check(CLI::PositiveNumber);
}

void add_backend_flags(CLI::App& cmd, FoliationOptions& o) {
  visit_options(o.fem, FlagAdder{cmd, "FEM backend (docs/fem.md)"});
  visit_options(o.levelset, FlagAdder{cmd, "Level-set backend (docs/levelset.md)"});
}

}  // namespace foliate::cli
