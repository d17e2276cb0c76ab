#pragma once
// Side-by-side run of both backends on one input (`foliate compare`): the same injection point and frame,
// each backend's own run folder and report, and the distance between their leaves.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "foliate/metrics/distance.hpp"
#include "foliate/pipeline/foliation.hpp"
#include "foliate/pipeline/report.hpp"

namespace foliate {

struct CompareOptions {
  /// Options of both runs; `foliation.backend` is ignored (both backends run, FEM first). Without an injection
  /// point the FEM run picks the default one and the level-set run is given the same point, so both share
  /// the frame too (make_frame depends only on the input, the point and `foliation.frame`).
  FoliationOptions foliation;
  /// Sampling of the leaf distances.
  DistanceOptions distance;
};

/// One backend's run and the figures of it that the comparison shows.
struct BackendRun {
  std::string backend;
  FoliationOptions options;  ///< the options this run had: the comparison's, with its backend and injection point
  Foliation result;
  double total_seconds = 0.0;  ///< wall time of foliate_mesh for this backend
  /// Peak resident memory while this backend ran, MiB. The peak is reset before each run (Linux
  /// /proc/self/clear_refs), so it includes what the process already held then (`baseline_rss_mb`).
  double peak_rss_mb = 0.0;
  double baseline_rss_mb = 0.0;
  /// Original volume enclosed by each flow step's leaf, as a fraction of the input's volume (1 at step 0).
  std::vector<double> step_volume_fraction;
};

/// A FEM leaf and the level-set flow state of the nearest enclosed original volume fraction. Every step of
/// the level-set run is a candidate, not only its written leaves, so the distance measures disagreement in
/// shape rather than the spacing of the leaves; the two fractions show how close the match is.
struct LeafMatch {
  int fem_leaf = 0;        ///< index of the written FEM leaf (fem/leaf_NNNN)
  int fem_step = 0;
  double fem_volume_fraction = 0.0;
  int levelset_step = 0;   ///< step of the level-set run
  int levelset_leaf = -1;  ///< the written level-set leaf of that step, -1 when the step was not written
  double levelset_volume_fraction = 0.0;
  /// Symmetric sampled distances (metrics/distance.hpp) divided by the input's bounding-box diagonal.
  double hausdorff = 0.0;
  double mean = 0.0;
};

struct Comparison {
  std::string input_name;
  Vec3 injection_point = Vec3::Zero();
  Frame frame;
  double bbox_diagonal = 0.0;  ///< of the input after validation repairs
  double input_volume = 0.0;
  BackendRun fem, levelset;  ///< fem.result keeps its leaves only: its flow steps' surfaces are dropped
  std::vector<LeafMatch> matches;  ///< one per written FEM leaf after leaf 0 (leaf 0 is the input in both)
  LeafMatch final_states;          ///< the last state of each run, whatever their fractions
  Stats stats;                     ///< the comparison's own stages (distances)
};

/// Makes the step callback shown during one backend's run (progress); may return an empty function.
using ProgressFactory = std::function<StepCallback(const std::string& backend)>;

/// Runs both backends on `input` (FEM first), writes each run folder as soon as its run ends (`dir`/fem and
/// `dir`/levelset: leaves and report.json, by write_run, so each report's peak memory is its own run's), then
/// measures the distances between their leaves and writes compare.json and compare.md. Everything goes to a
/// staging folder beside `dir` first and is renamed into place at the end, so `dir` appears whole; an existing
/// non-empty `dir` is refused with OutputError before any work unless `out.force`. `out.input_name` is
/// replaced by `input_name`. Throws what foliate_mesh and write_run throw (InvalidInput, UsageError,
/// OutputError), and Interrupted (nothing written) when `interrupter` was raised during either run. A solver
/// failure in one backend does not throw: its stop_reason says so and the comparison uses its leaves so far.
Comparison compare_backends(const SurfaceMesh& input, const std::string& input_name,
                            const std::filesystem::path& dir, const CompareOptions& options,
                            const RunOutputOptions& out, Interrupter& interrupter,
                            const ProgressFactory& progress = {});

/// compare.json (docs/benchmarks.md lists the fields).
std::string compare_json(const Comparison& c, const CompareOptions& options);

/// compare.md: the same figures as two Markdown tables.
std::string compare_markdown(const Comparison& c);

}  // namespace foliate
