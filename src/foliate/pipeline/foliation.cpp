#include "foliate/pipeline/foliation.hpp"

#include <algorithm>
#include <cmath>

#include "foliate/core/errors.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/metrics/distance.hpp"
#include "foliate/metrics/moments.hpp"
#include "foliate/metrics/nesting.hpp"
#include "foliate/remesh/remesh.hpp"

namespace foliate {
namespace {

/// initial_surface_error above which the run warns (1 % of the diagonal).
constexpr double kInitialErrorWarning = 0.01;

}  // namespace

std::unique_ptr<FlowBackend> make_backend(const std::string& name, const FoliationOptions& options) {
  if (name == "fem") return make_fem_backend(options.fem);
  if (name == "levelset") return make_levelset_backend(options.levelset);
  throw UsageError("unknown backend '" + name + "' (expected fem or levelset)");
}

FoliationMetrics measure_foliation(const FlowResult& flow, const std::vector<Leaf>& leaves) {
  FoliationMetrics m;
  if (flow.steps.empty()) return m;
  m.final_sphericity = flow.steps.back().sphericity;
  m.moment_drift = flow.moment_drift;
  m.quadratic_moment_drift = flow.quadratic_moment_drift;
  m.volume_growth_error = flow.volume_error;
  std::vector<SurfaceMesh> meshes;
  for (const Leaf& leaf : leaves) {
    meshes.push_back(leaf.mesh);
    m.genus_sequence.push_back(leaf.genus);
  }
  m.nesting = check_consecutive_nesting(meshes);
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

Foliation foliate_mesh(SurfaceMesh input, const FoliationOptions& options, Interrupter& interrupter,
                       const StepCallback& on_step) {
  Foliation out;
  auto backend = make_backend(options.backend, options);  // bad names fail before any work
  if (options.contain_leaves) check_options(options.containment);  // before the flow, not after it
  check_options(options.simplify);
  {
    ScopedTimer t(out.stats, "validation");
    out.validation = validate_or_repair(input, options.validation, options.repair, interrupter);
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

  out.flow = run_flow(*backend, inverted, options.flow, interrupter, on_step);
  out.backend_options = backend->option_values();
  out.stats.merge(out.flow.stats);
  out.warnings.insert(out.warnings.end(), out.flow.warnings.begin(), out.flow.warnings.end());
  double initial_error = 0.0;  // metrics.initial_surface_error
  if (!out.flow.steps.empty()) {
    // A uniform grid of the inverted domain is coarsest, in original coordinates, far from the source:
    // features there smaller than a voxel (gaps between fingers, thin handles) are lost before the flow
    // starts, and leaf 1 then sticks out of leaf 0 (the exact input) where gaps were filled.
    ScopedTimer t(out.stats, "metrics");
    initial_error = surface_distance(from_inverted(out.flow.steps.front().surface, out.frame), out.input).hausdorff /
                    bounding_box(out.input).diagonal();
    if (initial_error > kInitialErrorWarning) {
      out.warnings.push_back("the backend's first free surface departs from the input by up to " +
                             std::to_string(initial_error) +
                             " of the bounding-box diagonal (Hausdorff): input features smaller than the "
                             "discretization are lost, and leaf 1 may cross the input there (for the level "
                             "set, raise --ls-resolution)");
    }
    // A level set loses handles thinner than about a voxel of the inverted domain before the flow starts;
    // the genus sequence would then fall at step 0 for a reason that is not the flow.
    const int g_input = genus(out.input), g_first = genus(out.flow.steps.front().surface);
    if (g_first != g_input) {
      out.warnings.push_back("the backend's first free surface has genus " + std::to_string(g_first) +
                             " but the input has genus " + std::to_string(g_input) +
                             ": the discretization does not resolve the input's handles (for the level set, "
                             "raise --ls-resolution)");
    }
  }

  {
    ScopedTimer t(out.stats, "leaf_extraction");
    const std::vector<int> chosen = select_leaf_steps(out.flow.steps, options.leaves);
    const double edge = options.leaf_edge_length * bounding_box(out.input).diagonal();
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
        RemeshOptions r;
        r.target_edge_length = edge;
        leaf.mesh = isotropic_remesh(leaf.mesh, r);
        leaf.volume = enclosed_volume(leaf.mesh);
        leaf.genus = genus(leaf.mesh);
      }
      leaf.index = int(out.leaves.size());
      out.leaves.push_back(std::move(leaf));
    }
  }
  if (options.contain_leaves && out.flow.stop_reason == StopReason::Interrupted) {
    // The interrupter stays raised: the containment would stop at its first check and lose the leaves.
    out.warnings.push_back("the leaves are not contained (the run was interrupted): consecutive leaves may cross");
  } else if (options.contain_leaves) {
    ScopedTimer t(out.stats, "leaf_containment");
    std::vector<SurfaceMesh> meshes;
    for (const Leaf& leaf : out.leaves) meshes.push_back(leaf.mesh);
    out.containment = contain_leaves(meshes, options.containment, interrupter);
    for (std::size_t k = 0; k < meshes.size(); ++k) {
      if (!out.containment[k].changed()) continue;
      Leaf& leaf = out.leaves[k];
      leaf.mesh = std::move(meshes[k]);
      leaf.volume = enclosed_volume(leaf.mesh);
      leaf.genus = genus(leaf.mesh);
    }
  }
  if (options.simplify.target_faces > 0 && out.flow.stop_reason == StopReason::Interrupted) {
    out.warnings.push_back("the leaves are not simplified (the run was interrupted): they keep every face");
  } else if (options.simplify.target_faces > 0) {
    ScopedTimer t(out.stats, "leaf_simplification");
    std::vector<SurfaceMesh> meshes;
    for (const Leaf& leaf : out.leaves) meshes.push_back(leaf.mesh);
    out.simplification = simplify_leaves(meshes, options.simplify, interrupter);
    for (std::size_t k = 0; k < meshes.size(); ++k) {
      Leaf& leaf = out.leaves[k];
      leaf.mesh = std::move(meshes[k]);
      leaf.volume = enclosed_volume(leaf.mesh);  // edge collapses keep the genus
    }
  }
  {
    ScopedTimer t(out.stats, "metrics");
    out.metrics = measure_foliation(out.flow, out.leaves);
    out.metrics.initial_surface_error = initial_error;
  }
  return out;
}

}  // namespace foliate
