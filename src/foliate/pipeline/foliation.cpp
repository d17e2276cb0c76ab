#include "foliate/pipeline/foliation.hpp"

#include <algorithm>
#include <cmath>
#include <new>

#include "foliate/core/errors.hpp"
#include "foliate/core/memory_bound.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/metrics/distance.hpp"
#include "foliate/metrics/moments.hpp"
#include "foliate/metrics/nesting.hpp"
#include "foliate/remesh/remesh.hpp"

namespace foliate {
namespace {

/// initial_surface_error above which the run warns (1 % of the diagonal).
constexpr double kInitialErrorWarning = 0.01;

/// A stage's name (RunStop::stage) as words: leaf_containment -> leaf containment.
std::string in_words(std::string stage) {
  std::replace(stage.begin(), stage.end(), '_', ' ');
  return stage;
}

}  // namespace

std::unique_ptr<FlowBackend> make_backend(const std::string& name, const FoliationOptions& options) {
  if (name == "fem") return make_fem_backend(options.fem);
  if (name == "levelset") return make_levelset_backend(options.levelset);
  throw UsageError("unknown backend '" + name + "' (expected fem or levelset)");
}

void record_skipped(Foliation& run, const std::string& stage, const std::string& what) {
  run.stop.skipped.push_back(stage);
  const std::string why = run.stop.reason == StopReason::MaxMemory ? "the memory bound stopped the run"
                                                                    : "the run was interrupted";
  run.warnings.push_back(what + " (" + why + " during the " + in_words(run.stop.stage) + ")");
}

std::vector<SurfaceMesh> step_leaves(const Foliation& run, std::vector<int>& written) {
  std::vector<SurfaceMesh> leaves;
  written.clear();
  std::size_t w = 0;
  for (const FlowStep& s : run.flow.steps) {
    if (w == run.leaves.size()) break;
    if (run.leaves[w].step == s.step) {
      written.push_back(int(leaves.size()));
      leaves.push_back(run.leaves[w++].mesh);
    } else if (w > 0) {
      leaves.push_back(extract_leaf(s, run.frame).mesh);
    }
  }
  if (written.size() != run.leaves.size()) {
    leaves.clear();
    written.clear();
    for (const Leaf& leaf : run.leaves) leaves.push_back(leaf.mesh);
  }
  return leaves;
}

FoliationMetrics measure_foliation(const FlowResult& flow, const std::vector<Leaf>& leaves, bool check_nesting) {
  FoliationMetrics m;
  if (!flow.steps.empty()) m.final_sphericity = flow.steps.back().sphericity;
  m.moment_drift = flow.moment_drift;
  m.quadratic_moment_drift = flow.quadratic_moment_drift;
  m.volume_growth_error = flow.volume_error;
  std::vector<SurfaceMesh> meshes;
  for (const Leaf& leaf : leaves) {
    meshes.push_back(leaf.mesh);
    m.genus_sequence.push_back(leaf.genus);
  }
  if (!check_nesting || flow.steps.empty()) return m;
  m.nesting = check_consecutive_nesting(meshes);
  m.nesting_measured = true;
  m.nesting_violations = nesting_violations(m.nesting);
  for (std::size_t k = 0; k < m.nesting.size(); ++k) {
    const bool across = std::any_of(flow.surgeries.begin(), flow.surgeries.end(), [&](const SurgeryEvent& e) {
      return e.step > leaves[k].step && e.step <= leaves[k + 1].step;
    });
    m.across_surgery.push_back(across);
    if (across && !m.nesting[k].nested()) ++m.nesting_violations_across_surgery;
  }
  return m;
}

FoliationOptions every_step_leaves(FoliationOptions options) {
  options.leaves = 0;
  options.leaf_edge_length = 0.0;
  options.contain_leaves = false;
  return options;
}

Foliation foliate_mesh(SurfaceMesh input, const FoliationOptions& options, Interrupter& caller,
                       const StepCallback& on_step) {
  Foliation out;
  auto backend = make_backend(options.backend, options);  // bad names fail before any work
  if (options.contain_leaves) check_options(options.containment);  // before the flow, not after it
  check_options(options.simplify);
  if (!(options.max_memory_mb >= 0) || !std::isfinite(options.max_memory_mb)) {
    throw UsageError("max_memory_mb must be a number of MiB >= 0 (0: no bound)");
  }
  MemoryBoundInterrupter interrupter(caller, options.max_memory_mb);
  auto memory_exceeded = [&](const std::string& stage) {
    return "the memory bound of " + std::to_string(int(options.max_memory_mb)) + " MiB was exceeded during the " +
           stage + ": the resident memory reached " + std::to_string(int(interrupter.peak_mb())) + " MiB";
  };
  // What stopped the run in `stage`: the memory bound when its watcher raised the flag, else the caller.
  auto record_stop = [&](const char* stage, const std::string& error) {
    out.stop.stage = stage;
    if (interrupter.exceeded()) {
      out.stop.reason = StopReason::MaxMemory;
      out.stop.error = memory_exceeded(in_words(stage));
    } else {
      out.stop.reason = StopReason::Interrupted;
      out.stop.error = error;
    }
  };
  auto record_out_of_memory = [&](const char* stage) {
    out.stop = {StopReason::MaxMemory, stage, "out of memory: an allocation failed during the " + in_words(stage), {}};
  };
  // A post-processing stage that does not run or does not finish: the leaves stay as the stage before left them.
  auto skip = [&](const char* stage, const std::string& what) { record_skipped(out, stage, what); };
  {
    ScopedTimer t(out.stats, "validation");
    try {
      out.validation = validate_or_repair(input, options.validation, options.repair, interrupter);
    } catch (const Interrupted&) {
      // Before the flow nothing is written, so the memory bound ends the run as the error it is (exit 70).
      if (!interrupter.exceeded()) throw;
      throw ResourceError(memory_exceeded("validation of the input"));
    }
  }
  out.input = std::move(input);
  {
    ScopedTimer t(out.stats, "injection_point");
    if (options.injection_point) {
      check_injection_point(out.input, *options.injection_point);
      out.injection_point = *options.injection_point;
    } else {
      out.injection_point = default_injection_point(out.input, options.injection);
    }
  }
  out.frame = make_frame(out.input, out.injection_point, options.frame);
  const SurfaceMesh inverted = to_inverted(out.input, out.frame);

  try {
    out.flow = run_flow(*backend, inverted, options.flow, interrupter, on_step, options.checkpoint);
  } catch (const Interrupted& e) {
    // Stopped before step 0 (the first tet meshing, the level set's first grid): leaf 0 alone is written.
    out.flow.stop_reason = StopReason::Interrupted;
    out.flow.error = e.what();
    out.flow.stats = backend->stats();
  } catch (const ResourceError& e) {
    out.flow.stop_reason = StopReason::MaxMemory;
    out.flow.error = e.what();
    out.flow.stats = backend->stats();
  }
  if (out.flow.stop_reason == StopReason::Interrupted) {
    record_stop("flow", out.flow.error);
    out.flow.stop_reason = out.stop.reason;
    out.flow.error = out.stop.error;
  } else if (out.flow.stop_reason == StopReason::MaxMemory) {
    record_out_of_memory("flow");
    out.stop.error = out.flow.error;
  }
  out.backend_options = backend->option_values();
  out.stats.merge(out.flow.stats);
  out.warnings.insert(out.warnings.end(), out.flow.warnings.begin(), out.flow.warnings.end());
  std::optional<double> initial_error;  // metrics.initial_surface_error
  static const std::string kLevelSetResolutionHint =
      " (for the level set, raise --ls-original-resolution, or --ls-resolution with --ls-original-resolution 0)";
  if (!out.flow.steps.empty() && !out.stop.stopped()) {
    // A grid loses features smaller than about two voxels (gaps between fingers, thin handles; far from the
    // source on a grid of the inverted domain) before the flow starts, and leaf 1 then sticks out of leaf 0
    // (the exact input) where gaps were filled.
    ScopedTimer t(out.stats, "metrics");
    DistanceOptions d;
    d.interrupter = &interrupter;
    try {
      initial_error =
          surface_distance(from_inverted(out.flow.steps.front().surface, out.frame), out.input, d).hausdorff /
          bounding_box(out.input).diagonal();
    } catch (const Interrupted& e) {
      record_stop("metrics", e.what());
    }
    if (initial_error && *initial_error > kInitialErrorWarning) {
      out.warnings.push_back("the backend's first free surface departs from the input by up to " +
                             std::to_string(*initial_error) +
                             " of the bounding-box diagonal (Hausdorff): input features smaller than the "
                             "discretization are lost, and leaf 1 may cross the input there" +
                             kLevelSetResolutionHint);
    }
    // A level set loses handles thinner than about two voxels before the flow starts (or fuses parts closer);
    // the genus sequence would then fall at step 0 for a reason that is not the flow.
    const int g_input = genus(out.input), g_first = genus(out.flow.steps.front().surface);
    if (g_first != g_input) {
      out.warnings.push_back("the backend's first free surface has genus " + std::to_string(g_first) +
                             " but the input has genus " + std::to_string(g_input) +
                             ": the discretization does not resolve the input's handles" +
                             kLevelSetResolutionHint);
    }
  }

  {
    ScopedTimer t(out.stats, "leaf_extraction");
    const std::vector<int> chosen = select_leaf_steps(out.flow.steps, options.leaves);
    const double edge = options.leaf_edge_length * bounding_box(out.input).diagonal();
    int not_remeshed = 0;  // leaves after leaf 0 left unremeshed by a stop
    for (int i : chosen) {
      Leaf leaf = extract_leaf(out.flow.steps[i], out.frame);
      if (i == 0) {
        // Leaf 0 is the input boundary itself, bit for bit, so its measures are the input's, not those of
        // the backend's first free surface (a level set may not resolve every handle of the input).
        leaf.mesh = out.input;
        leaf.volume = enclosed_volume(leaf.mesh);
        leaf.genus = genus(leaf.mesh);
      }
      if (edge > 0 && i != 0) {
        if (!out.stop.stopped()) {
          RemeshOptions r;
          r.target_edge_length = edge;
          r.interrupter = &interrupter;
          try {
            check_interrupt(interrupter, "the leaf remeshing");  // a small leaf ends before the remesher polls
            leaf.mesh = isotropic_remesh(leaf.mesh, r);
            leaf.volume = enclosed_volume(leaf.mesh);
            leaf.genus = genus(leaf.mesh);
          } catch (const Interrupted&) {
            record_stop("leaf_extraction", "interrupted during the leaf remeshing");
          } catch (const std::bad_alloc&) {
            record_out_of_memory("leaf_extraction");
          }
        }
        if (out.stop.stopped()) ++not_remeshed;  // the flow's leaf, as it is
      }
      leaf.index = int(out.leaves.size());
      out.leaves.push_back(std::move(leaf));
    }
    if (out.flow.steps.empty()) {
      // Stopped before step 0: the input is leaf 0 all the same.
      Leaf leaf;
      leaf.mesh = out.input;
      leaf.inverted_volume = enclosed_volume(inverted);
      leaf.volume = enclosed_volume(leaf.mesh);
      leaf.genus = genus(leaf.mesh);
      out.leaves.push_back(std::move(leaf));
    }
    if (not_remeshed > 0) {
      skip("leaf_extraction", std::to_string(not_remeshed) + " of the leaves are not remeshed to the leaf edge "
                              "length: they keep the backend's triangulation");
    }
  }
  // A post-processing stage of the leaves: `run` changes the meshes, `keep` takes them into the leaves. It is
  // skipped on a stopped run, and a stop inside it leaves the leaves as the stage before left them.
  auto leaf_stage = [&](const char* stage, const std::string& missing, auto&& run, auto&& keep) {
    if (!out.stop.stopped()) {
      ScopedTimer t(out.stats, stage);
      std::vector<SurfaceMesh> meshes;
      for (const Leaf& leaf : out.leaves) meshes.push_back(leaf.mesh);
      try {
        run(meshes);
      } catch (const Interrupted& e) {
        record_stop(stage, e.what());
      } catch (const std::bad_alloc&) {
        record_out_of_memory(stage);
      }
      if (!out.stop.stopped()) return keep(meshes);
    }
    skip(stage, missing);
  };
  if (options.contain_leaves) {
    leaf_stage(
        "leaf_containment", "the leaves are not contained: consecutive leaves may cross",
        [&](std::vector<SurfaceMesh>& meshes) {
          out.containment = contain_leaves(meshes, options.containment, interrupter);
        },
        [&](std::vector<SurfaceMesh>& meshes) {
          for (std::size_t k = 0; k < meshes.size(); ++k) {
            if (!out.containment[k].changed()) continue;
            Leaf& leaf = out.leaves[k];
            leaf.mesh = std::move(meshes[k]);
            leaf.volume = enclosed_volume(leaf.mesh);
            leaf.genus = genus(leaf.mesh);
          }
        });
  }
  if (options.simplify.target_faces > 0) {
    leaf_stage(
        "leaf_simplification", "the leaves are not simplified: they keep every face",
        [&](std::vector<SurfaceMesh>& meshes) {
          out.simplification = simplify_leaves(meshes, options.simplify, interrupter);
        },
        [&](std::vector<SurfaceMesh>& meshes) {
          for (std::size_t k = 0; k < meshes.size(); ++k) {
            Leaf& leaf = out.leaves[k];
            leaf.mesh = std::move(meshes[k]);
            leaf.volume = enclosed_volume(leaf.mesh);  // edge collapses keep the genus
          }
        });
  }
  {
    ScopedTimer t(out.stats, "metrics");
    // A stopped run keeps the figures the flow measured as it went, not the geometric checks.
    out.metrics = measure_foliation(out.flow, out.leaves, !out.stop.stopped());
  }
  if (out.stop.stopped()) {
    record_skipped(out, "metrics",
                   "the leaves' nesting is not checked" +
                       std::string(initial_error ? "" : ", nor the first free surface's distance to the input") +
                       ": report.json leaves those figures out");
  }
  out.metrics.surface_error_measured = initial_error.has_value();
  out.metrics.initial_surface_error = initial_error.value_or(0.0);
  return out;
}

}  // namespace foliate
