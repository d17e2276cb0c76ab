#pragma once
// The interface both backends implement (FEM on tets, level set on OpenVDB). The shared driver
// (flow/driver.hpp) owns the time loop, the injection rate, the stopping test and leaf emission.
#include <map>
#include <string>
#include <vector>

#include "foliate/core/progress.hpp"
#include "foliate/core/errors.hpp"
#include "foliate/core/stats.hpp"
#include "foliate/flow/state_io.hpp"
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

/// A change of the free surface's topology made by a backend to continue past a flow singularity (the FEM
/// surgery of the paper's Section 2.9), for the report and the progress output.
struct SurgeryEvent {
  int step = 0;              ///< the driver step at whose end it happened
  int degenerate_faces = 0;  ///< the count d that triggered it (criterion "contact": the faces the update would make intersect)
  int faces_removed = 0;     ///< d plus the faces removed to keep the rest one manifold piece
  int holes = 0;             ///< openings filled
  int genus_before = 0;
  int genus_after = 0;
  std::string criterion;     ///< "area" or "sdf" (the one actually used at that step), or "contact"
};

/// SurgeryEvent in a stored state (flow/checkpoint.hpp).
inline void put_event(StateWriter& w, const SurgeryEvent& e) {
  for (int v : {e.step, e.degenerate_faces, e.faces_removed, e.holes, e.genus_before, e.genus_after}) w.put(v);
  w.put(e.criterion);
}
inline SurgeryEvent get_event(StateReader& r) {
  SurgeryEvent e;
  for (int* v : {&e.step, &e.degenerate_faces, &e.faces_removed, &e.holes, &e.genus_before, &e.genus_after}) r.get(*v);
  r.get(e.criterion);
  return e;
}

class FlowBackend {
 public:
  virtual ~FlowBackend() = default;

  /// "fem" or "levelset", as in report.json.
  virtual std::string name() const = 0;

  /// Discretizes the domain bounded by `inverted_boundary` (closed, outward-oriented, in inverted
  /// coordinates, enclosing the unit ball and so the source at the origin).
  virtual void initialize(const SurfaceMesh& inverted_boundary, Interrupter& interrupter) = 0;

  /// One step of the Hele-Shaw injection flow (paper, Eqs. 6 to 8): solve Laplace Phi = Q delta_0 with
  /// Phi = 0 on the free surface, and move the surface by dtau * u_n, u_n = -dPhi/dn. `injection_rate` is
  /// Q < 0 (injection); the enclosed volume grows by |Q| dtau. Throws StepRejected when the step's front is
  /// unusable but a smaller step may not be.
  virtual void advance(double injection_rate, double dtau, Interrupter& interrupter) = 0;

  /// Keeps the state that the next advance() starts from; restore() returns to it, so that the driver can take
  /// back a step that its step control rejects (flow/driver.hpp). Stats keep counting the rejected work.
  virtual void save() = 0;
  virtual void restore() = 0;

  /// Writes everything the next advance() depends on, stats included, so that read_state() in another process
  /// continues the flow exactly as this one would have (flow/checkpoint.hpp, `foliate run --resume`).
  virtual void write_state(StateWriter&) const {
    throw UsageError("the " + name() + " backend cannot store its state");
  }
  /// In place of initialize(): the state write_state() wrote, read back.
  virtual void read_state(StateReader&, Interrupter&) {
    throw UsageError("the " + name() + " backend cannot read a stored state");
  }

  /// The current free surface in inverted coordinates: closed and outward-oriented.
  virtual SurfaceMesh free_surface() const = 0;

  /// Per-stage timings and counters accumulated since initialize().
  virtual const Stats& stats() const = 0;

  /// The backend's options with their values, for the report (booleans as 0/1).
  virtual std::map<std::string, double> option_values() const = 0;

  /// Topology changes since initialize(), in order.
  virtual std::vector<SurgeryEvent> surgeries() const { return {}; }

  /// Findings that do not stop the run (a fallback taken), each message once, since initialize().
  virtual std::vector<std::string> warnings() const { return {}; }
};

}  // namespace foliate
