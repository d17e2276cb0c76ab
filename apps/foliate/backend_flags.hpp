#pragma once
// Command-line flags of the shared flow options and of each backend's options (docs/cli.md).
#include <CLI/CLI.hpp>

#include "foliate/pipeline/foliation.hpp"

namespace foliate::cli {

void add_flow_flags(CLI::App& cmd, FoliationOptions& o);
void add_backend_flags(CLI::App& cmd, FoliationOptions& o);

}  // namespace foliate::cli
