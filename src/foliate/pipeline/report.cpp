#include "foliate/pipeline/report.hpp"

#include <CGAL/version.h>
#include <Eigen/Core>
#include <boost/version.hpp>
#include <nlohmann/json.hpp>
#include <openvdb/version.h>
#include <tbb/global_control.h>
#include <tbb/version.h>

#include <cstdio>
#include <iomanip>
#include <sstream>

#include "foliate/core/atomic_file.hpp"
#include "foliate/core/errors.hpp"
#include "foliate/core/stats.hpp"
#include "foliate/core/version.hpp"
#include "foliate/input/io.hpp"
#include "foliate/mesh/measures.hpp"

namespace foliate {
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

// The figures a stopped run did not measure are left out (FoliationMetrics::nesting_measured, ...).
json metrics_object(const FoliationMetrics& m) {
  json j;
  j["final_sphericity"] = m.final_sphericity;
  if (m.nesting_measured) {
    j["nesting_violations"] = m.nesting_violations;
    j["nesting_violations_across_surgery"] = m.nesting_violations_across_surgery;
  }
  j["moment_drift"] = m.moment_drift;
  j["quadratic_moment_drift"] = m.quadratic_moment_drift;
  j["volume_growth_error"] = m.volume_growth_error;
  j["genus_sequence"] = m.genus_sequence;
  if (m.surface_error_measured) j["initial_surface_error"] = m.initial_surface_error;
  return j;
}

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

// The versions of the libraries this build compiled against: a result may depend on them (CGAL's meshing,
// OpenVDB's tools).
json dependency_versions() {
  return {{"cgal", CGAL_VERSION_STR},
          {"openvdb", OPENVDB_LIBRARY_VERSION_STRING},
          {"eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                        std::to_string(EIGEN_MINOR_VERSION)},
          {"tbb", TBB_VERSION_STRING},
          {"boost", std::to_string(BOOST_VERSION / 100000) + "." + std::to_string(BOOST_VERSION / 100 % 1000) + "." +
                        std::to_string(BOOST_VERSION % 100)},
          {"nlohmann_json", std::to_string(NLOHMANN_JSON_VERSION_MAJOR) + "." +
                                std::to_string(NLOHMANN_JSON_VERSION_MINOR) + "." +
                                std::to_string(NLOHMANN_JSON_VERSION_PATCH)}};
}

json options_json(const FoliationOptions& o, const std::map<std::string, double>& backend_options,
                  const RunOutputOptions& out) {
  json j;
  j["backend"] = o.backend;
  j["leaves"] = o.leaves;
  j["format"] = out.format;
  j["leaf_edge_length"] = o.leaf_edge_length;
  j["leaf_faces"] = o.simplify.target_faces;
  j["contain_leaves"] = o.contain_leaves;
  j["contain_gap"] = o.containment.gap;
  j["injection_point"] = o.injection_point ? vec(*o.injection_point) : json("default");
  j["frame_margin"] = o.frame.margin;
  j["max_memory_mb"] = o.max_memory_mb;
  j["flow"] = option_table_values(o.flow);
  j["validation"] = {{"check_self_intersections", o.validation.check_self_intersections},
                     {"allow_multiple_components", o.validation.allow_multiple_components},
                     {"flatten_folds", o.validation.flatten_folds},
                     {"repair", o.repair.enabled}};
  j[o.backend] = backend_options;
  return j;
}

}  // namespace

std::string leaf_file_name(int k, const std::string& format) {
  std::ostringstream s;
  s << "leaf_" << std::setw(4) << std::setfill('0') << k << "." << format;
  return s.str();
}

std::string metrics_json(const FoliationMetrics& metrics) { return metrics_object(metrics).dump(); }

namespace {

json repair_object(const RepairSummary& r) {
  json j = {{"method", r.method},
            {"defect", r.defect},
            {"hausdorff", r.hausdorff},
            {"vertices_before", r.vertices_before},
            {"faces_before", r.faces_before},
            {"vertices_after", r.vertices_after},
            {"faces_after", r.faces_after},
            {"volume_before", r.volume_before},
            {"volume_after", r.volume_after},
            {"boundary_edges_before", r.boundary_edges_before},
            {"holes_filled", r.holes_filled},
            {"intersecting_pairs_before", r.intersecting_pairs_before},
            {"components_before", r.components_before},
            {"components_dropped", r.components_dropped},
            {"alpha", r.alpha},
            {"offset", r.offset},
            {"seconds", r.seconds}};
  if (!r.local_failure.empty()) j["local_failure"] = r.local_failure;
  return j;
}

}  // namespace

std::string repair_json(const RepairSummary& r) { return repair_object(r).dump(); }

std::string report_json(const Foliation& run, const FoliationOptions& options, const RunOutputOptions& out,
                        double total_seconds) {
  json j;
  j["schema"] = 1;
  j["tool_version"] = version();
  j["git_commit"] = git_commit();
  j["input"] = out.input_name;
  if (!out.input_sha256.empty()) j["input_sha256"] = out.input_sha256;
  j["threads"] = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  j["dependencies"] = dependency_versions();
  j["backend"] = options.backend;
  j["injection_point"] = vec(run.injection_point);
  j["frame"] = {{"center", vec(run.frame.center)}, {"scale", run.frame.scale}};
  j["options"] = options_json(options, run.backend_options, out);
  j["repairs"] = run.validation.repairs;
  if (!run.validation.repair.method.empty()) j["input_repair"] = repair_object(run.validation.repair);
  std::vector<std::string> warnings = run.validation.warnings;
  warnings.insert(warnings.end(), run.warnings.begin(), run.warnings.end());
  j["warnings"] = warnings;
  j["converged"] = run.flow.converged;
  j["stop_reason"] = to_string(run.flow.stop_reason);
  if (!run.flow.error.empty()) j["error"] = run.flow.error;
  if (run.stop.stopped()) {
    j["stopped"] = {{"reason", to_string(run.stop.reason)},
                    {"stage", run.stop.stage},
                    {"error", run.stop.error},
                    {"skipped", run.stop.skipped}};
  }
  j["steps"] = run.flow.steps.empty() ? 0 : run.flow.steps.back().step;
  json leaves = json::array();
  const double diagonal = bounding_box(run.input).diagonal();
  for (const Leaf& leaf : run.leaves) {
    json entry = {{"index", leaf.index},
                      {"file", leaf_file_name(leaf.index, out.format)},
                      {"step", leaf.step},
                      {"time", leaf.time},
                      {"injected_volume", leaf.injected_volume},
                      {"inverted_volume", leaf.inverted_volume},
                      {"volume", leaf.volume},
                      {"genus", leaf.genus},
                      {"components", edge_connected_components(leaf.mesh)},
                      {"vertices", leaf.mesh.vertices.size()},
                      {"faces", leaf.mesh.faces.size()}};
    // How this leaf sits in the previous one (metrics/nesting.hpp), depth relative to the input's diagonal.
    const std::size_t pair = std::size_t(leaf.index) - 1;
    if (leaf.index > 0 && pair < run.metrics.nesting.size()) {
      const NestingCheck& c = run.metrics.nesting[pair];
      entry["nesting"] = {{"nested", c.nested()},
                          {"surfaces_intersect", c.surfaces_intersect},
                          {"outside_samples", c.outside_samples},
                          {"outside_depth", diagonal > 0 ? c.outside_depth / diagonal : 0.0},
                          {"across_surgery", pair < run.metrics.across_surgery.size() &&
                                                 run.metrics.across_surgery[pair] != 0}};
    }
    if (std::size_t(leaf.index) < run.containment.size() && leaf.index > 0) {
      const LeafContainment& c = run.containment[leaf.index];
      entry["containment"] = {{"cuts", c.cuts}, {"unfolded", c.unfolded}, {"untangled", c.untangled}, {"distance", c.distance}};
      if (!c.failure.empty()) entry["containment"]["failure"] = c.failure;
    }
    if (std::size_t(leaf.index) < run.simplification.size()) {
      const LeafSimplification& s = run.simplification[leaf.index];
      entry["simplification"] = {{"mode", s.mode},
                                 {"faces_before", s.faces_before},
                                 {"faces_after", s.faces_after},
                                 {"deviation", s.deviation},
                                 {"self_intersections", s.self_intersections}};
    }
    leaves.push_back(entry);
  }
  j["leaves"] = leaves;
  j["metrics"] = metrics_object(run.metrics);
  json steps = json::array();
  for (const FlowStep& s : run.flow.steps) {
    steps.push_back({{"step", s.step},
                     {"volume_fraction", s.original_volume / run.flow.steps.front().original_volume},
                     {"rejected_tries", s.rejected},
                     {"time", s.time},
                     {"injection_rate", s.injection_rate},
                     {"injected_volume", s.injected_volume},
                     {"inverted_volume", s.inverted_volume},
                     {"rho", s.rho},
                     {"sphericity", s.sphericity},
                     // The driver's convergence check counts the same way (mesh/measures.hpp).
                     {"genus", genus(s.surface)},
                     {"components", edge_connected_components(s.surface)}});
  }
  j["flow_steps"] = steps;
  json surgeries = json::array();
  for (const SurgeryEvent& e : run.flow.surgeries) {
    surgeries.push_back({{"step", e.step},
                         {"criterion", e.criterion},
                         {"degenerate_faces", e.degenerate_faces},
                         {"faces_removed", e.faces_removed},
                         {"holes", e.holes},
                         {"genus_before", e.genus_before},
                         {"genus_after", e.genus_after}});
  }
  j["surgeries"] = surgeries;
  j["timing"] = {{"total_s", total_seconds}, {"stages", run.stats.seconds}};
  j["counts"] = run.stats.counts;
  j["peak_rss_mb"] = peak_rss_mb();
  if (!out.extra_report_json.empty()) {
    const json extra = json::parse(out.extra_report_json);  // named: items() only refers to it
    for (const auto& [key, value] : extra.items()) j[key] = value;
  }
  return j.dump(2) + "\n";
}

void check_output_dir(const fs::path& dir, bool force) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw OutputError(dir.string() + " exists and is not a folder");
    if (!fs::is_empty(dir, ec) && !force) {
      throw OutputError(dir.string() + " exists and is not empty (use --force to replace it)");
    }
  }
  fs::path folder = fs::absolute(dir).lexically_normal();
  if (folder.filename().empty()) folder = folder.parent_path();  // "out/" is the folder out
  const fs::path parent = folder.parent_path();
  if (!fs::is_directory(parent, ec)) throw OutputError("the folder " + parent.string() + " does not exist");
}

void write_run(const fs::path& dir, const Foliation& run, const FoliationOptions& options,
               const RunOutputOptions& out, double total_seconds) {
  check_output_dir(dir, out.force);
  write_folder_atomically(dir, [&](const fs::path& staging) {
    for (const Leaf& leaf : run.leaves) {
      const bool textured = out.uv && out.format == "obj" && out.uv->face.size() == leaf.mesh.faces.size();
      write_mesh(staging / leaf_file_name(leaf.index, out.format), leaf.mesh, textured ? out.uv : nullptr);
    }
    const std::string report = report_json(run, options, out, total_seconds);
    write_file_atomically(staging / "report.json", [&](std::ostream& o) { o << report; });
    if (out.extra_files) out.extra_files(staging);
  });
}

}  // namespace foliate
