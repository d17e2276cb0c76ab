#pragma once
// The inspection of an input, shared by `foliate inspect` and the Python module's inspect(): validation with
// its repairs, the measures, the injection point and the inverted domain, as one JSON document
// (docs/cli.md lists its members).
#include <optional>
#include <string>

#include "foliate/core/progress.hpp"
#include "foliate/input/injection.hpp"
#include "foliate/input/mesh_repair.hpp"

namespace foliate {

struct InspectOptions {
  ValidationOptions validation;
  RepairOptions repair;
  std::optional<Vec3> injection_point;  ///< checked when given; default: input/injection.hpp
  InjectionOptions injection;
};

/// Validates `mesh` (with its repairs, and --repair's when asked), finds or checks the injection point and
/// measures the inverted domain. `input_name` becomes the document's "input" member; an empty name leaves the
/// member out. Throws InvalidInput as validate_or_repair() and check_injection_point() do; `interrupter` is
/// polled during --repair.
std::string inspect_json(SurfaceMesh mesh, const InspectOptions& options, const std::string& input_name,
                         Interrupter& interrupter);

}  // namespace foliate
