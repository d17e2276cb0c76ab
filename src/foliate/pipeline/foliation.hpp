#pragma once
// The whole job for one input: validate, pick the injection point, normalize and invert, run a backend
// through the shared driver, extract leaves and measure them. The CLI, `compare` and the benchmarks call this.
#include <optional>
#include <string>
#include <vector>

#include "foliate/fem/fem_backend.hpp"
#include "foliate/flow/driver.hpp"
#include "foliate/inversion/inversion.hpp"
#include "foliate/leaves/containment.hpp"
#include "foliate/leaves/leaf.hpp"
#include "foliate/leaves/simplify.hpp"
#include "foliate/levelset/levelset_backend.hpp"
#include "foliate/input/injection.hpp"
#include "foliate/input/mesh_repair.hpp"
#include "foliate/input/validate.hpp"
#include "foliate/metrics/nesting.hpp"

namespace foliate {

struct FoliationOptions {
  std::string backend = "fem";           ///< "fem" or "levelset"
  std::optional<Vec3> injection_point;   ///< original coordinates; default: mesh/injection.hpp
  int leaves = 10;                       ///< leaves written, spread by enclosed volume; <= 0 keeps every step
  /// Remesh each written leaf to this edge length, relative to the input's bounding-box diagonal; 0 keeps the
  /// backend's triangulation.
  double leaf_edge_length = 0.0;
  /// Clip each written leaf to the inside of its predecessors (leaves/containment.hpp), after the remeshing
  /// of leaf_edge_length; the report gives each leaf's cuts and distance to the unclipped leaf. On by
  /// default: the FEM's leaves cross where consecutive fronts nearly coincide (docs/fem.md, "Nesting"); leaves
  /// that nest, as the level set's do, are left as they are.
  bool contain_leaves = true;
  ContainmentOptions containment;
  /// Decimate every written leaf to about simplify.target_faces faces, after the containment, keeping the
  /// nesting (leaves/simplify.hpp). Off (0) by default: decimation costs fidelity (report.json gives each
  /// leaf's deviation) and a few seconds per level-set leaf, and the leaves' own resolution is what the
  /// quality figures describe.
  SimplifyOptions simplify;
  ValidationOptions validation;
  /// Off by default: an invalid input is rejected (exit 65) unless the user asks for its repair.
  RepairOptions repair;
  InjectionOptions injection;
  FrameOptions frame;
  FlowOptions flow;
  FemOptions fem;
  LevelSetOptions levelset;
};

/// Quality figures of a run, all computed from the run itself (method notes, section 3).
struct FoliationMetrics {
  double final_sphericity = 0.0;        ///< sphericity deviation of the last free surface about the source
  int nesting_violations = 0;           ///< consecutive written leaves that intersect or are not inside
  std::vector<NestingCheck> nesting;    ///< per consecutive pair (k, k + 1) of written leaves
  /// Per consecutive pair: whether a surgery (FlowResult::surgeries, paper Section 2.9) happened between the two
  /// leaves' steps, where the leaves need not nest; and how many of the nesting violations are such pairs.
  std::vector<char> across_surgery;
  int nesting_violations_across_surgery = 0;
  double moment_drift = 0.0;            ///< max over steps of |m1(t) - m1(0)| / vol(t)^(4/3), inverted domain
  double quadratic_moment_drift = 0.0;  ///< max over steps of the traceless quadratic drift, / vol^(5/3)
  double volume_growth_error = 0.0;     ///< |(vol(T) - vol(0)) - injected| / injected, inverted domain
  std::vector<int> genus_sequence;      ///< genus of each written leaf
  /// How faithfully the backend's first free surface represents the input: their symmetric Hausdorff
  /// distance in original coordinates, relative to the input's bounding-box diagonal.
  double initial_surface_error = 0.0;
};

struct Foliation {
  SurfaceMesh input;  ///< after validation repairs (and --repair's)
  ValidationReport validation;
  Vec3 injection_point = Vec3::Zero();
  Frame frame;
  FlowResult flow;
  std::vector<Leaf> leaves;  ///< the written leaves, outermost to innermost; leaf 0 is the input boundary
  std::vector<LeafContainment> containment;  ///< per leaf, with contain_leaves; empty otherwise
  std::vector<LeafSimplification> simplification;  ///< per leaf, with simplify.target_faces > 0; empty otherwise
  FoliationMetrics metrics;
  /// Findings about the run that do not stop it (report.json `warnings`, after the validation's).
  std::vector<std::string> warnings;
  std::map<std::string, double> backend_options;
  Stats stats;               ///< every stage's seconds, the backend's counts
};

/// Runs the whole job. Throws InvalidInput (validation, injection point), UsageError (options); a solver
/// failure or interruption mid-flow does not throw: `flow.stop_reason` says so and the leaves so far are kept.
Foliation foliate_mesh(SurfaceMesh input, const FoliationOptions& options, Interrupter& interrupter,
                       const StepCallback& on_step = {});

/// The backend named `name` ("fem" or "levelset") with the options of `options`; UsageError otherwise.
std::unique_ptr<FlowBackend> make_backend(const std::string& name, const FoliationOptions& options);

/// Fills `metrics` of a finished foliation (nesting, drift, volume growth, genus sequence).
FoliationMetrics measure_foliation(const FlowResult& flow, const std::vector<Leaf>& leaves);

}  // namespace foliate
