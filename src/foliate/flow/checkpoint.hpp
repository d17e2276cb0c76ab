#pragma once
// Stored flow states, so that a run stopped at any point (interrupted, out of time, killed) continues later
// from its last completed step and ends with the leaves an uninterrupted run gives (`foliate run --resume`).
// After every step the driver writes, each file atomically: the step's free surface (step_NNNN.mesh, once),
// the backend's state after it (backend_NNNN.state), then flow.state, which names that step and so commits
// it; the backend state of the step before is removed last. A state folder therefore always holds one
// consistent state, whatever moment the process died at.
#include <filesystem>
#include <string>
#include <vector>

#include "foliate/core/stats.hpp"
#include "foliate/flow/backend.hpp"
#include "foliate/flow/driver.hpp"

namespace foliate {

/// The driver's own state between steps (flow/driver.cpp).
struct DriverState {
  std::vector<FlowStep> steps;
  double gain = 1.0;   ///< Section 3.1's gain
  double q_cap = 0.0;  ///< the step control's cap on |Q|
  int rejected = 0;    ///< tries taken back so far
  std::vector<std::string> over_bound;  ///< the step control's warnings so far
  Stats stats;                          ///< the driver's own timings (flow_total, checkpoint)
};

/// What must be equal for a stored flow to continue as the same flow: the backend, its options, the
/// inverted boundary, and the flow options but for the limits a resumed run sets anew (max_steps,
/// time_budget_s). A SHA-256 digest.
std::string flow_fingerprint(const FlowBackend& backend, const SurfaceMesh& inverted_boundary,
                             const FlowOptions& options);

/// Writes the state after the last of `state.steps` into `dir` (created if needed). Step surfaces with an
/// index below `stored_steps` are taken as already there; returns the new count of stored step surfaces.
/// Throws OutputError or IoError when a file cannot be written.
std::size_t write_checkpoint(const std::filesystem::path& dir, const std::string& fingerprint,
                             const DriverState& state, const FlowBackend& backend, std::size_t stored_steps);

/// Reads the state in `dir` into `backend` (in place of initialize()) and returns the driver's. Throws
/// InputUnreadable when `dir` holds no state, InvalidInput when a file is corrupt or of another format version,
/// UsageError when the state is another flow's (its fingerprint differs: another input, backend or options).
DriverState read_checkpoint(const std::filesystem::path& dir, const std::string& fingerprint, FlowBackend& backend,
                            Interrupter& interrupter);

/// Whether `dir` holds a committed state (its flow.state).
bool has_checkpoint(const std::filesystem::path& dir);

/// Puts the state files of `from` into the folder `to` (created): hard links where the file system allows,
/// else copies. The files are never rewritten in place, so linked folders cannot change each other.
void link_checkpoint(const std::filesystem::path& from, const std::filesystem::path& to);

}  // namespace foliate
