// foliate inspect: validation, repairs (--repair's too), counts, genus, volume, bounding box, injection point and the
// inverted domain's extent, as JSON on stdout.
#include <iostream>

#include "cli.hpp"
#include "foliate/core/errors.hpp"
#include "foliate/pipeline/inspect.hpp"

namespace foliate::cli {
namespace {

struct InspectArgs {
  std::string input, injection;
  bool no_self_intersection = false;
  bool no_flatten_folds = false;
  bool repair = false;
};

int inspect(const InspectArgs& a) {
  LoadedInput in = load_input(a.input);
  InspectOptions options;
  options.validation.check_self_intersections = !a.no_self_intersection;
  options.validation.flatten_folds = !a.no_flatten_folds;
  options.repair.enabled = a.repair;
  if (!a.injection.empty()) options.injection_point = parse_point(a.injection);
  try {
    std::cout << inspect_json(std::move(in.mesh), options, in.name, interrupter()) << "\n";
  } catch (const InvalidInput& e) {
    throw InvalidInput(in.name + ": " + e.what());  // validation does not know the file's name
  }
  return kOk;
}

}  // namespace

void add_inspect(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* cmd = app.add_subcommand("inspect", "Validate an input and print its measures and the inverted domain as JSON");
  cmd->add_option("input", args->input, "Input mesh (.obj .off .ply .stl); the embedded default shape if omitted");
  cmd->add_option("--injection", args->injection, "Injection point x,y,z in input coordinates (default: deep interior point)");
  cmd->add_flag("--no-self-intersection-check", args->no_self_intersection,
                "Skip the self-intersection test (faster on large meshes; a self-intersecting input then goes unreported)");
  cmd->add_flag("--no-flatten-folds", args->no_flatten_folds,
                "Report the input's flaps folded into the solid without moving them");
  cmd->add_flag("--repair", args->repair,
                "Repair an input that validation rejects as `run --repair` does and report the repair under input_repair");
  cmd->callback([args, &exit_code] { exit_code = inspect(*args); });
}

}  // namespace foliate::cli
