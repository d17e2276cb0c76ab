// foliate compare: run both backends on one input with the same injection point and frame, write both run
// folders and compare.json / compare.md (docs/benchmarks.md).
#include <unistd.h>

#include <algorithm>
#include <iostream>
#include <memory>

#include "backend_flags.hpp"
#include "cli.hpp"
#include "foliate/render/cross_section.hpp"
#include "pictures.hpp"
#include "foliate/compare/compare.hpp"
#include "foliate/core/errors.hpp"

namespace foliate::cli {
namespace {

struct CompareArgs {
  std::string input, out = "compare", injection, format = "ply";
  bool force = false;
  Verbosity verbosity;
  CompareOptions options;
};

int compare(CompareArgs& a) {
  if (a.format != "ply" && a.format != "obj" && a.format != "off" && a.format != "stl") {
    throw UsageError("compare: --format must be ply, obj, off or stl");
  }
  if (a.options.distance.samples < 100) throw UsageError("compare: --samples must be at least 100");
  if (!a.injection.empty()) a.options.foliation.injection_point = parse_point(a.injection);
  LoadedInput in = load_input(a.input);

  RunOutputOptions out;
  out.input_sha256 = in.sha256;
  out.format = a.format;
  out.force = a.force;
  const Verbosity v = a.verbosity;
  const FlowOptions flow = a.options.foliation.flow;
  const ProgressFactory progress = [v, flow](const std::string& backend) -> StepCallback {
    StepCallback bar = make_progress(v, flow, backend);
    if (!bar || v.verbose) return bar;
    // The bar redraws one line: end it when the backend's run is over (the next backend's first step).
    return [bar, backend, first = std::make_shared<bool>(true)](const FlowStep& s) {
      if (s.step == 0 && !*first) std::cerr << "\n";
      *first = false;
      bar(s);
    };
  };
  if (!v.quiet) std::cerr << "foliate compare: " << in.name << ": fem, then levelset\n";
  const Comparison c = compare_backends(in.mesh, in.name, a.out, a.options, out, interrupter(), progress);
  // Side by side: the z section through the injection point of both backends' leaves, at one scale.
  const auto section = std::filesystem::path(a.out) / "sections.png";
  write_comparison_png(section, render_input(c.fem.result, in.name + ": fem and levelset"), "fem", render_input(c.levelset.result, "levelset"),
                       "levelset", parse_plane("z", c.fem.result.injection_point));
  if (!v.quiet) {
    if (isatty(2) && !v.verbose) std::cerr << "\n";
    for (const BackendRun* r : {&c.fem, &c.levelset}) {
      const FlowResult& f = r->result.flow;
      std::cerr << "foliate: " << r->backend << ": " << r->result.leaves.size() << " leaves, "
                << (f.steps.empty() ? 0 : f.steps.back().step) << " steps, "
                << (f.converged ? "converged" : "not converged: " + to_string(f.stop_reason)) << ", "
                << r->result.metrics.nesting_violations << " nesting violations, " << r->total_seconds << " s\n";
    }
    double max_h = 0;
    for (const LeafMatch& m : c.matches) max_h = std::max(max_h, m.hausdorff);
    std::cerr << "foliate: max Hausdorff distance between matched leaves " << max_h
              << " of the bounding-box diagonal; report in " << a.out << "/compare.md\n";
  }
  for (const BackendRun* r : {&c.fem, &c.levelset}) {
    if (r->result.flow.stop_reason == StopReason::SolverError) {
      std::cerr << "foliate: " << r->backend << " solver failure: " << r->result.flow.error
                << "; its leaves so far are compared\n";
      return kSoftware;
    }
  }
  return kOk;
}

}  // namespace

void add_compare(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<CompareArgs>();
  CLI::App* cmd = app.add_subcommand(
      "compare", "Run both backends on one input (same injection point and frame); write fem/, levelset/, "
                 "compare.json and compare.md into --out");
  cmd->add_option("input", a->input, "Input mesh (.obj .off .ply .stl) or builtin:NAME; the embedded default shape if omitted");
  cmd->add_option("--out", a->out, "Output folder (created; refused if it exists and is not empty)")->capture_default_str();
  cmd->add_flag("--force", a->force, "Replace an existing output folder once the new comparison is complete");
  cmd->add_option("--injection", a->injection, "Injection point x,y,z in input coordinates (default: deep interior point, found by the FEM run and given to the level-set run)");
  cmd->add_option("--leaves", a->options.foliation.leaves, "Leaves written per backend, spread evenly by enclosed volume (0: every step)")
      ->capture_default_str();
  cmd->add_option("--format", a->format, "Leaf file format: ply, obj, off or stl")->capture_default_str();
  cmd->add_option("--leaf-edge", a->options.foliation.leaf_edge_length,
                  "Remesh written leaves to this edge length, relative to the input's bounding-box diagonal (0: keep)")
      ->capture_default_str();
  cmd->add_option("--samples", a->options.distance.samples, "Sample points per surface for the leaf distances")
      ->capture_default_str();
  add_flow_flags(*cmd, a->options.foliation);
  add_backend_flags(*cmd, a->options.foliation);
  cmd->add_flag("--quiet,-q", a->verbosity.quiet, "No progress or summary on stderr");
  cmd->add_flag("--verbose,-v", a->verbosity.verbose, "One progress line per step on stderr, even when it is not a terminal");
  cmd->callback([a, &exit_code] { exit_code = compare(*a); });
}

}  // namespace foliate::cli
