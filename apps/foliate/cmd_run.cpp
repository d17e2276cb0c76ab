// foliate run: foliate one input with one backend, write the leaves and report.json.
#include <chrono>
#include <iostream>

#include "backend_flags.hpp"
#include "run_options.hpp"
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "foliate/mapping/leaf_field.hpp"
#include "foliate/mapping/same_triangulation.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/input/validate.hpp"
#include "pictures.hpp"
#include "foliate/core/errors.hpp"
#include "foliate/core/memory_bound.hpp"
#include "foliate/pipeline/report.hpp"

namespace foliate::cli {
namespace {

// Run's own stages after foliate_mesh (none polls: each is bounded by the leaves' size) start only while
// nothing stopped the run: an interruption or the memory bound skips them, and the leaves are written as
// they are. True when `stage` is skipped.
bool skip_after_stop(Foliation& r, const FoliationOptions& o, const char* stage, const std::string& words,
                     const std::string& what) {
  if (!r.stop.stopped()) {
    double rss = 0;
    if (interrupter().wasInterrupted(-1)) {
      r.stop = {StopReason::Interrupted, stage, "interrupted before the " + words, {}};
    } else if (o.max_memory_mb > 0 && (rss = current_rss_mb()) > o.max_memory_mb) {
      r.stop = {StopReason::MaxMemory, stage,
                "the memory bound of " + std::to_string(int(o.max_memory_mb)) + " MiB was exceeded before the " +
                    words + ": the resident memory reached " + std::to_string(int(rss)) + " MiB",
                {}};
    }
  }
  if (!r.stop.stopped()) return false;
  record_skipped(r, stage, what);
  return true;
}

int run(RunArgs& a) {
  const auto begin = std::chrono::steady_clock::now();
  if (a.out.empty()) throw UsageError("run: --out DIR is required");
  check_run_args(a, "run");
  check_output_dir(a.out, a.force);  // before the long run, not after
  LoadedInput in = load_input(a.input);
  if (a.same_triangulation && !in.uv.face.empty()) {
    // Validate with the UVs so a repair (reorientation) keeps them attached to their corners; the
    // pipeline's own validation then finds nothing left to repair. A rejected mesh goes to the pipeline as
    // given: it rejects it, or with --repair repairs it into new faces that the UVs do not fit.
    SurfaceMesh mesh = in.mesh;
    TextureCoords uv = in.uv;
    try {
      validate(mesh, a.options.validation, &uv);
      in.mesh = std::move(mesh);
      in.uv = std::move(uv);
    } catch (const InvalidInput&) {
      if (a.options.repair.enabled) {
        in.uv = TextureCoords{};
        if (!a.verbosity.quiet) {
          std::cerr << "foliate: warning: --repair replaces the input's faces: the leaves carry no texture "
                       "coordinates\n";
        }
      }
    }
  }

  const StepCallback progress = make_progress(a.verbosity, a.options.flow, a.options.backend);
  Foliation result;
  try {
    result = foliate_mesh(std::move(in.mesh), a.options, interrupter(), progress);
  } catch (const InvalidInput& e) {
    throw InvalidInput(in.name + ": " + e.what());  // validation does not know the file's name
  }
  if (progress && !a.verbosity.verbose) std::cerr << "\n";

  RunOutputOptions out;
  TextureCoords leaf_uv;
  if (a.same_triangulation &&
      !skip_after_stop(result, a.options, "same_triangulation", "same triangulation",
                       "the leaves do not have the input's triangulation (--same-triangulation)")) {
    std::vector<SurfaceMesh> leaves;
    for (const Leaf& leaf : result.leaves) leaves.push_back(leaf.mesh);
    const SameTriangulation st = project_same_triangulation(result.input, leaves, result.injection_point);
    nlohmann::ordered_json fit = nlohmann::ordered_json::array();
    for (std::size_t k = 0; k < st.leaves.size(); ++k) {
      result.leaves[k].mesh = st.leaves[k];
      result.leaves[k].volume = enclosed_volume(st.leaves[k]);
      fit.push_back({{"index", k},
                     {"max_distance", st.fit[k].max_distance},
                     {"mean_distance", st.fit[k].mean_distance},
                     {"flipped", st.fit[k].flipped},
                     {"degenerate", st.fit[k].degenerate},
                     {"contained_vertices", st.fit[k].contained_vertices},
                     {"containment_move", st.fit[k].containment_move}});
    }
    nlohmann::ordered_json extra;
    extra["same_triangulation"] = {{"nesting_violations", st.nesting_violations},
                                   {"non_nested", st.non_nested},
                                   {"fit", fit}};
    out.extra_report_json = extra.dump();
    if (!in.uv.face.empty()) {
      leaf_uv = texture_for_folder(in.uv, std::filesystem::path(in.name).parent_path(), a.out);
      out.uv = &leaf_uv;
    }
  }
  out.format = a.format;
  out.input_name = in.name;
  out.input_sha256 = in.sha256;
  out.force = a.force;
  const bool pictures_wanted =
      !a.no_pictures &&
      !skip_after_stop(result, a.options, "pictures", "pictures", "no sections.png, viewer.html or paraview/ are written");
  const bool field_wanted =
      a.field_voxel > 0 && !skip_after_stop(result, a.options, "field", "field", "no field.vdb is written (--field)");
  RenderInput pictures;
  if (pictures_wanted) pictures = render_input(result, in.name + " (" + a.options.backend + ")");
  out.extra_files = [&](const std::filesystem::path& staging) {
    if (pictures_wanted) write_pictures(staging, pictures);
    if (field_wanted) {
      std::vector<SurfaceMesh> leaves;
      LeafFieldGridOptions g;
      g.voxel_size = a.field_voxel;
      for (const Leaf& leaf : result.leaves) {
        leaves.push_back(leaf.mesh);
        g.leaf_times.push_back(leaf.time);
      }
      write_leaf_field_vdb(staging / "field.vdb", LeafField(std::move(leaves), result.injection_point), g);
    }
  };
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  write_run(a.out, result, a.options, out, total);

  const FlowResult& f = result.flow;
  if (!a.verbosity.quiet) {
    for (const std::string& w : result.validation.warnings) std::cerr << "foliate: warning: " << w << "\n";
    for (const std::string& w : result.warnings) std::cerr << "foliate: warning: " << w << "\n";
    std::cerr << "foliate: " << result.leaves.size() << " leaves in " << a.out << " ("
              << (f.steps.empty() ? 0 : f.steps.back().step) << " steps, " << (f.converged ? "converged" : "not converged: " + to_string(f.stop_reason)) << ", "
              << (result.metrics.nesting_measured ? std::to_string(result.metrics.nesting_violations) + " nesting violations"
                                                  : std::string("nesting not checked"))
              << ", " << total << " s)\n";
  }
  if (result.stop.reason == StopReason::Interrupted) {
    std::cerr << "foliate: " << result.stop.error << "; the leaves computed so far are written\n";
    return kInterrupted;
  }
  if (result.stop.reason == StopReason::MaxMemory) {
    std::cerr << "foliate: " << result.stop.error << "; the leaves computed so far are written (--max-memory)\n";
    return kSoftware;
  }
  if (f.stop_reason == StopReason::SolverError) {
    std::cerr << "foliate: solver failure: " << f.error << "; the leaves computed so far are written\n";
    return kSoftware;
  }
  return kOk;
}

}  // namespace

void check_run_args(RunArgs& a, const std::string& command) {
  if (a.format != "ply" && a.format != "obj" && a.format != "off" && a.format != "stl") {
    throw UsageError(command + ": --format must be ply, obj, off or stl");
  }
  if (a.field_voxel < 0) throw UsageError(command + ": --field must be a voxel size > 0");
  if (a.same_triangulation && a.options.simplify.target_faces > 0) {
    // Same-triangulation leaves have the input's connectivity by definition; decimating them would break it.
    throw UsageError(command + ": --leaf-faces and --same-triangulation exclude each other (the leaves then have "
                     "the input's connectivity: decimate the input instead)");
  }
  if (!a.injection.empty()) a.options.injection_point = parse_point(a.injection);
}

void add_run_options(CLI::App& cmd, RunArgs& a) {
  cmd.add_option("--backend", a.options.backend, "fem (the paper's tetrahedral FEM) or levelset (OpenVDB narrow band)")
      ->check(CLI::IsMember({"fem", "levelset"}))
      ->capture_default_str();
  cmd.add_option("--injection", a.injection, "Injection point x,y,z in input coordinates (default: deep interior point)");
  cmd.add_option("--leaves", a.options.leaves, "Number of leaves written, spread evenly by enclosed volume, first and last included (0: every step)")
      ->capture_default_str();
  cmd.add_option("--format", a.format, "Leaf file format: ply, obj, off or stl")->capture_default_str();
  cmd.add_option("--leaf-edge", a.options.leaf_edge_length,
                 "Remesh written leaves to this edge length, relative to the input's bounding-box diagonal (0: keep)")
      ->capture_default_str();
  cmd.add_option("--leaf-faces", a.options.simplify.target_faces,
                 "Decimate every written leaf to about N faces (CGAL edge collapse, Garland-Heckbert quadrics) after the "
                 "containment, refusing every collapse that would meet a neighbouring leaf or the leaf itself, so leaves "
                 "stay nested and keep more faces only where a neighbour is near; report.json gives each leaf's "
                 "simplification (0: keep every face)")
      ->capture_default_str();
  cmd.add_flag("!--no-contain-leaves", a.options.contain_leaves,
               "Write the flow's leaves as they are. By default every leaf that crosses its predecessor is clipped to "
               "the inside of its predecessors by exact Boolean intersection (the FEM's leaves cross where fronts nearly "
               "coincide); a leaf that intersects itself is first smoothed or replaced by the region it encloses; "
               "report.json gives each leaf's cuts and its distance to the flow's leaf");
  cmd.add_option("--contain-gap", a.options.containment.gap,
                 "Gap of the leaf containment between consecutive leaves, relative to the input's bounding-box diagonal")
      ->capture_default_str();
  cmd.add_flag("--same-triangulation", a.same_triangulation,
               "Give every leaf the input's connectivity by projecting its vertices leaf by leaf (Section 2.7); with an "
               "OBJ input that has texture coordinates and --format obj, every leaf carries the input's UVs and material");
  cmd.add_option("--field", a.field_voxel,
                 "Also write field.vdb: the leaf parameter (k on leaf k, between leaves in between) and the front's arrival "
                 "time at every interior point, OpenVDB grids with this voxel size relative to the bounding-box diagonal");
  cmd.add_flag("--no-pictures", a.no_pictures, "Skip sections.png, viewer.html and paraview/ in the output folder");
  cmd.add_option("--max-memory", a.options.max_memory_mb,
                 "Stop the run once its resident memory exceeds this many MiB, in whatever stage, writing the leaves "
                 "so far and exiting 70 (0: no bound)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  add_flow_flags(cmd, a.options);
  add_backend_flags(cmd, a.options);
}

void add_run(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "Foliate an input: write leaf_NNNN files and report.json into --out");
  cmd->add_option("input", a->input, "Input mesh (.obj .off .ply .stl); the embedded default shape if omitted");
  cmd->add_option("--out", a->out, "Output folder (created; refused if it exists and is not empty)")->required();
  cmd->add_flag("--force", a->force, "Replace an existing output folder once the new run is complete");
  add_run_options(*cmd, *a);
  cmd->add_flag("--quiet,-q", a->verbosity.quiet, "No progress or summary on stderr");
  cmd->add_flag("--verbose,-v", a->verbosity.verbose, "One progress line per step on stderr, even when it is not a terminal");
  cmd->callback([a, &exit_code] { exit_code = run(*a); });
}

}  // namespace foliate::cli
