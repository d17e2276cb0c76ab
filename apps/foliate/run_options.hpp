#pragma once
// The options of `foliate run`, shared with `foliate batch`, which registers the same flags (so they are checked
// before any run starts and listed by its --help) and passes the given ones on to each run.
#include <CLI/CLI.hpp>
#include <string>

#include "cli.hpp"
#include "foliate/pipeline/foliation.hpp"

namespace foliate::cli {

struct RunArgs {
  std::string input, out, injection, format = "ply";
  bool force = false;
  std::string resume;  ///< --resume DIR: continue the stopped run in DIR
  bool no_checkpoint = false;
  bool no_pictures = false;
  bool same_triangulation = false;
  double field_voxel = 0.0;
  Verbosity verbosity;
  FoliationOptions options;
};

/// Registers run's options other than INPUT, --out, --force and the verbosity flags.
void add_run_options(CLI::App& cmd, RunArgs& a);

/// The checks of run's options that CLI11's validators do not make (UsageError, prefixed with `command`);
/// parses --injection into the options.
void check_run_args(RunArgs& a, const std::string& command);

}  // namespace foliate::cli
