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
  /// Bound on the process's resident memory in MiB (core/memory_bound.hpp); 0 bounds nothing. Over it the
  /// run stops in whatever stage it is, as an interruption would, and keeps the leaves so far (StopReason::
  /// MaxMemory). Off by default: the memory a run may take depends on the machine and what else runs there.
  double max_memory_mb = 0.0;
  /// Where the flow stores its state after every step, and whether it continues from a state stored there
  /// (flow/checkpoint.hpp). Nothing is stored by default; `foliate run` stores it for --resume.
  FlowCheckpoint checkpoint;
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
  /// Whether initial_surface_error and the nesting figures (nesting, across_surgery and their counts) were
  /// measured. A stopped run (Foliation::stop) skips the measures it has not made yet: on large leaves they take
  /// seconds (7 s for armadillo.off's first five level-set leaves), and the leaves come first.
  bool surface_error_measured = false;
  bool nesting_measured = false;
};

/// How a run ended that an interruption or the memory bound stopped, in any stage (report.json `stopped`).
struct RunStop {
  StopReason reason = StopReason::None;  ///< Interrupted or MaxMemory; None when nothing stopped the run
  /// The stage it stopped in: "flow" (from the backend's initialization on), "leaf_extraction",
  /// "leaf_containment", "leaf_simplification", or a stage of the caller's ("pictures", ...).
  std::string stage;
  std::string error;                 ///< what stopped it, with the resident memory and the bound for MaxMemory
  /// The post-processing of the leaves that did not run or did not finish, in order; a warning names each.
  std::vector<std::string> skipped;
  bool stopped() const { return reason != StopReason::None; }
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
  /// Set when an interruption or the memory bound stopped the run; flow.stop_reason says so too when that
  /// happened during the flow.
  RunStop stop;
};

/// `options` with every flow step written as a leaf, as the flow gave it (not remeshed, not contained): the
/// leaves the volumetric map interpolates between. The containment's clips of each leaf against every
/// predecessor grow with the square of the steps (hand.off's 38 FEM steps: over 9 minutes, the map 24 s
/// without), and the map's projection contains its own leaves.
FoliationOptions every_step_leaves(FoliationOptions options);

/// Runs the whole job. Throws InvalidInput (validation, injection point), UsageError (options). Neither a
/// solver failure during the flow nor an interruption or the memory bound in any stage after the validation
/// throws: `flow.stop_reason` and `stop` say so, and the leaves computed so far are kept (only leaf 0, the
/// input, when it stopped before the flow's step 0; the leaves as the flow gave them when it stopped before
/// or during their post-processing). A solver failure before step 0 throws SolverError.
Foliation foliate_mesh(SurfaceMesh input, const FoliationOptions& options, Interrupter& interrupter,
                       const StepCallback& on_step = {});

/// Records that the post-processing `stage` of a stopped run (run.stop) does not run or does not finish: adds
/// it to run.stop.skipped, and a warning that says `what` is missing and why.
void record_skipped(Foliation& run, const std::string& stage, const std::string& what);

/// The leaf of every flow step, outermost to innermost, in original coordinates, with the written leaves
/// (`run.leaves`, as their post-processing left them) at their own steps; `written` gets their indices. A run
/// whose leaves are not among its steps (stopped before step 0) gives the written leaves alone.
std::vector<SurfaceMesh> step_leaves(const Foliation& run, std::vector<int>& written);

/// The backend named `name` ("fem" or "levelset") with the options of `options`; UsageError otherwise.
std::unique_ptr<FlowBackend> make_backend(const std::string& name, const FoliationOptions& options);

/// Fills `metrics` of a finished foliation (drift, volume growth, genus sequence, and with `check_nesting`
/// the nesting of consecutive leaves); all but initial_surface_error.
FoliationMetrics measure_foliation(const FlowResult& flow, const std::vector<Leaf>& leaves, bool check_nesting = true);

}  // namespace foliate
