#include "foliate/compare/compare.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "foliate/core/atomic_file.hpp"
#include "foliate/core/errors.hpp"
#include "foliate/core/version.hpp"
#include "foliate/mesh/measures.hpp"

namespace foliate {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

/// Resets the process's peak resident set size to its current size (Linux >= 4.0), so the peak read after
/// a run is that run's. False where the kernel does not offer it; the peak is then the process's.
bool reset_peak_rss() {
  std::ofstream f("/proc/self/clear_refs");
  f << "5";
  f.flush();
  return bool(f);
}

BackendRun run_backend(const std::string& name, const SurfaceMesh& input, const CompareOptions& options,
                       const std::optional<Vec3>& injection_point, Interrupter& interrupter,
                       const ProgressFactory& progress) {
  BackendRun run;
  run.backend = name;
  FoliationOptions& o = run.options;
  o = options.foliation;
  o.backend = name;
  if (injection_point) o.injection_point = injection_point;
  reset_peak_rss();
  run.baseline_rss_mb = peak_rss_mb();
  const auto begin = std::chrono::steady_clock::now();
  run.result = foliate_mesh(input, o, interrupter, progress ? progress(name) : StepCallback{});
  run.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  run.peak_rss_mb = peak_rss_mb();
  if (run.result.stop.reason == StopReason::Interrupted) throw Interrupted("compare: interrupted during the " + name + " run");
  if (run.result.stop.reason == StopReason::MaxMemory) {
    throw ResourceError("compare: the " + name + " run: " + run.result.stop.error);
  }
  // Step 0 is the input itself, as its leaf 0 is (and as the distances below use it): the level set's first
  // state is its grid surface, whose volume differs from the input's by the grid error (0.5 % on the test's
  // bumpy sphere).
  const double v0 = enclosed_volume(run.result.input);
  for (const FlowStep& s : run.result.flow.steps) {
    run.step_volume_fraction.push_back(s.step == 0 ? 1.0 : extract_leaf(s, run.result.frame).volume / v0);
  }
  return run;
}

/// The step of `fractions` nearest to `target`.
int nearest_step(const std::vector<double>& fractions, double target) {
  int best = 0;
  for (int i = 1; i < int(fractions.size()); ++i) {
    if (std::abs(fractions[i] - target) < std::abs(fractions[best] - target)) best = i;
  }
  return best;
}

LeafMatch match_leaf(const Comparison& c, const Leaf& fem_leaf, int levelset_step, const DistanceOptions& d) {
  LeafMatch m;
  m.fem_leaf = fem_leaf.index;
  m.fem_step = fem_leaf.step;
  m.fem_volume_fraction = fem_leaf.volume / c.input_volume;
  const FlowStep& s = c.levelset.result.flow.steps[levelset_step];
  m.levelset_step = s.step;
  m.levelset_volume_fraction = c.levelset.step_volume_fraction[levelset_step];
  for (const Leaf& l : c.levelset.result.leaves) {
    if (l.step == s.step) m.levelset_leaf = l.index;
  }
  // Leaf 0 of a run is the input itself, bit for bit; any other state is the inverted-back free surface.
  const SurfaceMesh other = levelset_step == 0 ? c.levelset.result.input : extract_leaf(s, c.frame).mesh;
  const SurfaceDistance dist = surface_distance(fem_leaf.mesh, other, d);
  m.hausdorff = dist.hausdorff / c.bbox_diagonal;
  m.mean = dist.mean / c.bbox_diagonal;
  return m;
}

json run_json(const BackendRun& r) {
  const Foliation& f = r.result;
  json j = {{"folder", r.backend},
            {"converged", f.flow.converged},
            {"stop_reason", to_string(f.flow.stop_reason)},
            {"steps", f.flow.steps.empty() ? 0 : f.flow.steps.back().step},
            {"leaves", f.leaves.size()},
            {"final_volume_fraction", r.step_volume_fraction.empty() ? 1.0 : r.step_volume_fraction.back()},
            {"total_s", r.total_seconds},
            {"stages", f.stats.seconds},
            {"counts", f.stats.counts},
            {"peak_rss_mb", r.peak_rss_mb},
            {"baseline_rss_mb", r.baseline_rss_mb}};
  j.update(json::parse(metrics_json(f.metrics)));
  if (!f.flow.error.empty()) j["error"] = f.flow.error;
  return j;
}

json match_json(const LeafMatch& m) {
  return {{"fem_leaf", m.fem_leaf},
          {"fem_step", m.fem_step},
          {"fem_volume_fraction", m.fem_volume_fraction},
          {"levelset_step", m.levelset_step},
          {"levelset_leaf", m.levelset_leaf},
          {"levelset_volume_fraction", m.levelset_volume_fraction},
          {"hausdorff", m.hausdorff},
          {"mean", m.mean}};
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

std::string general(double v) {
  std::ostringstream s;
  s << std::setprecision(3) << v;
  return s.str();
}

std::string genus_text(const std::vector<int>& g) {
  // Runs of equal genus as "0x9, 1x2": a sequence of 10 to 100 leaves stays readable.
  std::string out;
  for (std::size_t i = 0; i < g.size();) {
    std::size_t j = i;
    while (j < g.size() && g[j] == g[i]) ++j;
    if (!out.empty()) out += ", ";
    out += std::to_string(g[i]) + "x" + std::to_string(j - i);
    i = j;
  }
  return out.empty() ? "-" : out;
}

/// The stage names of both runs, in order of the FEM run's time then the level-set run's.
std::vector<std::string> stage_names(const Comparison& c) {
  std::vector<std::pair<double, std::string>> order;
  for (const auto& [name, s] : c.fem.result.stats.seconds) order.push_back({-s, name});
  for (const auto& [name, s] : c.levelset.result.stats.seconds) {
    if (!c.fem.result.stats.seconds.count(name)) order.push_back({1.0 / (1.0 + s), name});
  }
  std::sort(order.begin(), order.end());
  std::vector<std::string> names;
  for (const auto& p : order) names.push_back(p.second);
  return names;
}

}  // namespace

Comparison compare_backends(const SurfaceMesh& input, const std::string& input_name, const fs::path& dir,
                            const CompareOptions& options, const RunOutputOptions& out, Interrupter& interrupter,
                            const ProgressFactory& progress) {
  check_output_dir(dir, out.force);
  RunOutputOptions run_out = out;
  run_out.input_name = input_name;
  run_out.force = false;
  Comparison c;
  write_folder_atomically(dir, [&](const fs::path& staging) {
    c.input_name = input_name;
    c.fem = run_backend("fem", input, options, options.foliation.injection_point, interrupter, progress);
    write_run(staging / "fem", c.fem.result, c.fem.options, run_out, c.fem.total_seconds);
    c.injection_point = c.fem.result.injection_point;
    c.frame = c.fem.result.frame;
    c.bbox_diagonal = bounding_box(c.fem.result.input).diagonal();
    c.input_volume = enclosed_volume(c.fem.result.input);
    // The FEM flow surfaces are not needed past this point (the matches use its written leaves): free them
    // before the level-set run so its peak memory is not inflated by them; the per-step figures stay.
    for (FlowStep& s : c.fem.result.flow.steps) s.surface = SurfaceMesh{};

    c.levelset = run_backend("levelset", input, options, c.injection_point, interrupter, progress);
    write_run(staging / "levelset", c.levelset.result, c.levelset.options, run_out, c.levelset.total_seconds);
    if ((c.levelset.result.frame.center - c.frame.center).norm() != 0 || c.levelset.result.frame.scale != c.frame.scale) {
      throw SolverError("compare: the two runs ended up with different frames");
    }

    {
      ScopedTimer t(c.stats, "distances");
      for (const Leaf& leaf : c.fem.result.leaves) {
        if (leaf.index == 0) continue;
        check_interrupt(interrupter, "compare: leaf distances");
        const int s = nearest_step(c.levelset.step_volume_fraction, leaf.volume / c.input_volume);
        c.matches.push_back(match_leaf(c, leaf, s, options.distance));
      }
      if (!c.fem.result.leaves.empty() && !c.levelset.result.flow.steps.empty()) {
        c.final_states = match_leaf(c, c.fem.result.leaves.back(), int(c.levelset.result.flow.steps.size()) - 1,
                                    options.distance);
      }
    }

    const std::string report = compare_json(c, options);
    write_file_atomically(staging / "compare.json", [&](std::ostream& o) { o << report; });
    const std::string md = compare_markdown(c);
    write_file_atomically(staging / "compare.md", [&](std::ostream& o) { o << md; });
  });
  return c;
}

std::string compare_json(const Comparison& c, const CompareOptions& options) {
  json j;
  j["schema"] = 1;
  j["tool_version"] = version();
  j["git_commit"] = git_commit();
  j["input"] = c.input_name;
  j["injection_point"] = vec(c.injection_point);
  j["frame"] = {{"center", vec(c.frame.center)}, {"scale", c.frame.scale}};
  j["bbox_diagonal"] = c.bbox_diagonal;
  j["input_volume"] = c.input_volume;
  j["distance_samples"] = options.distance.samples;
  j["backends"] = {{"fem", run_json(c.fem)}, {"levelset", run_json(c.levelset)}};
  json matches = json::array();
  for (const LeafMatch& m : c.matches) matches.push_back(match_json(m));
  j["matches"] = matches;
  j["final_states"] = match_json(c.final_states);
  double max_h = 0, sum_mean = 0;
  for (const LeafMatch& m : c.matches) {
    max_h = std::max(max_h, m.hausdorff);
    sum_mean += m.mean;
  }
  j["summary"] = {{"max_hausdorff", max_h}, {"average_mean", c.matches.empty() ? 0.0 : sum_mean / c.matches.size()}};
  j["timing"] = {{"stages", c.stats.seconds}};
  return j.dump(2) + "\n";
}

std::string compare_markdown(const Comparison& c) {
  std::ostringstream md;
  const BackendRun* runs[2] = {&c.fem, &c.levelset};
  md << "# foliate compare: " << c.input_name << "\n\n";
  md << "Injection point (" << general(c.injection_point.x()) << ", " << general(c.injection_point.y()) << ", "
     << general(c.injection_point.z()) << "), frame scale " << general(c.frame.scale)
     << ", bounding-box diagonal " << general(c.bbox_diagonal) << ". Run folders: `fem/`, `levelset/`.\n\n";
  md << "| | fem | levelset |\n| --- | --- | --- |\n";
  auto row = [&](const std::string& name, auto value) {
    md << "| " << name << " | " << value(*runs[0]) << " | " << value(*runs[1]) << " |\n";
  };
  row("converged", [](const BackendRun& r) {
    return std::string(r.result.flow.converged ? "yes" : "no") + " (" + to_string(r.result.flow.stop_reason) + ")";
  });
  row("steps", [](const BackendRun& r) {
    return std::to_string(r.result.flow.steps.empty() ? 0 : r.result.flow.steps.back().step);
  });
  row("total time (s)", [](const BackendRun& r) { return fixed(r.total_seconds, 2); });
  for (const std::string& stage : stage_names(c)) {
    row("&nbsp;&nbsp;" + stage + " (s)", [&](const BackendRun& r) {
      auto it = r.result.stats.seconds.find(stage);
      return it == r.result.stats.seconds.end() ? std::string("-") : fixed(it->second, 2);
    });
  }
  row("peak memory (MiB)", [](const BackendRun& r) { return fixed(r.peak_rss_mb, 0); });
  row("final sphericity", [](const BackendRun& r) { return general(r.result.metrics.final_sphericity); });
  row("final volume fraction", [](const BackendRun& r) {
    return general(r.step_volume_fraction.empty() ? 1.0 : r.step_volume_fraction.back());
  });
  row("nesting violations", [](const BackendRun& r) { return std::to_string(r.result.metrics.nesting_violations); });
  row("moment drift", [](const BackendRun& r) { return general(r.result.metrics.moment_drift); });
  row("quadratic moment drift", [](const BackendRun& r) { return general(r.result.metrics.quadratic_moment_drift); });
  row("volume-growth error", [](const BackendRun& r) { return general(r.result.metrics.volume_growth_error); });
  row("genus sequence", [](const BackendRun& r) { return genus_text(r.result.metrics.genus_sequence); });
  row("error", [](const BackendRun& r) { return r.result.flow.error.empty() ? std::string("-") : r.result.flow.error; });

  md << "\n## Leaf distances\n\nEach FEM leaf against the level-set flow state of the nearest enclosed volume "
        "fraction (of the input's volume). Distances are symmetric, sampled, and relative to the input's "
        "bounding-box diagonal.\n\n";
  md << "| fem leaf | fem fraction | levelset step (leaf) | levelset fraction | Hausdorff | mean |\n"
        "| --- | --- | --- | --- | --- | --- |\n";
  auto match_row = [&](const std::string& label, const LeafMatch& m) {
    md << "| " << label << " | " << fixed(m.fem_volume_fraction, 4) << " | " << m.levelset_step
       << (m.levelset_leaf >= 0 ? " (" + std::to_string(m.levelset_leaf) + ")" : std::string()) << " | "
       << fixed(m.levelset_volume_fraction, 4) << " | " << general(m.hausdorff) << " | " << general(m.mean)
       << " |\n";
  };
  for (const LeafMatch& m : c.matches) match_row(std::to_string(m.fem_leaf), m);
  match_row("final vs final", c.final_states);
  return md.str();
}

}  // namespace foliate
