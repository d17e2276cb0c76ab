#pragma once
// Shared pieces of the command-line tool: input loading, option parsing helpers, progress, exit codes.
#include <CLI/CLI.hpp>
#include <string>

#include "foliate/core/progress.hpp"
#include "foliate/flow/driver.hpp"
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate::cli {

/// Documented exit codes (docs/cli.md).
enum ExitCode : int {
  kOk = 0, kBatchFailures = 1, kUsage = 64, kDataErr = 65, kNoInput = 66, kSoftware = 70, kCantCreate = 73, kIoErr = 74,
  kInterrupted = 130
};

/// The input named on the command line: a mesh file, or an embedded shape "builtin:NAME" (default, sphere,
/// bumpy, torus); the default shape when `path` is empty.
struct LoadedInput {
  SurfaceMesh mesh;
  std::string name;  ///< the path as given, or "builtin:default"
  TextureCoords uv;  ///< an OBJ's texture coordinates and material, else empty
  std::string sha256;  ///< of the file's bytes; empty for an embedded shape
};
LoadedInput load_input(const std::string& path);

/// Parses "x,y,z" (UsageError otherwise).
Vec3 parse_point(const std::string& text);

/// Verbosity shared by the commands.
struct Verbosity {
  bool quiet = false;
  bool verbose = false;
};

/// Step callback that draws a progress bar on stderr when it is a terminal (step, sphericity, elapsed, ETA),
/// prints one line per step with --verbose, and nothing with --quiet or when stderr is not a terminal.
StepCallback make_progress(const Verbosity& v, const FlowOptions& flow, const std::string& label);

/// The process-wide interrupter raised by SIGINT / SIGTERM (installed by main).
FlagInterrupter& interrupter();

/// Registers each subcommand; each returns its exit code through the callback it installs.
void add_inspect(CLI::App& app, int& exit_code);
void add_run(CLI::App& app, int& exit_code);
void add_compare(CLI::App& app, int& exit_code);
void add_map(CLI::App& app, int& exit_code);
void add_render(CLI::App& app, int& exit_code);
void add_batch(CLI::App& app, int& exit_code);

}  // namespace foliate::cli
