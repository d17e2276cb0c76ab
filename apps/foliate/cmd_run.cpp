// foliate run: foliate one input with one backend, write the leaves and report.json.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <initializer_list>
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
#include "foliate/core/atomic_file.hpp"
#include "foliate/core/errors.hpp"
#include "foliate/core/memory_bound.hpp"
#include "foliate/flow/checkpoint.hpp"
#include "foliate/pipeline/report.hpp"

namespace foliate::cli {
namespace {
namespace fs = std::filesystem;

/// The folder beside DIR where a run stores its flow state while it runs (flow/checkpoint.hpp) and the
/// command it was started with; a run that stops before its end keeps them in DIR/state.
fs::path state_folder(const std::string& out) {
  fs::path p = fs::absolute(fs::path(out)).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.parent_path() / ("." + p.filename().string() + ".state");
}

bool named(const std::initializer_list<const char*>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// The flags a resumed run takes anew: the limits and how it talks.
const std::initializer_list<const char*> kGivenAnew = {"--max-steps", "--time-budget", "--max-memory", "--quiet",
                                                         "--verbose"};

// The flags that are not part of a run's stored command: those, and where and whether it writes.
bool run_specific(const std::string& name) {
  return named(kGivenAnew, name) || named({"--out", "--force", "--resume", "--help", "--no-checkpoint"}, name);
}

/// The stored command: a run's other flags as given, and its input as an absolute path, so that --resume
/// parses them again to the same options from any folder.
std::vector<std::string> stored_arguments(const CLI::App& cmd, const RunArgs& a) {
  std::vector<std::string> args;
  if (!a.input.empty()) {
    args.push_back(a.input.rfind("builtin:", 0) == 0 ? a.input : fs::absolute(a.input).lexically_normal().string());
  }
  for (const CLI::Option* opt : cmd.get_options()) {
    const std::string name = opt->get_name();
    if (opt->count() == 0 || name.empty() || opt->get_positional() || run_specific(name)) continue;
    if (opt->get_expected_max() == 0) {
      for (std::size_t k = 0; k < opt->count(); ++k) args.push_back(name);  // a flag
    } else {
      for (const std::string& r : opt->results()) args.push_back(name + "=" + r);
    }
  }
  return args;
}

/// The flags given on the command line, by their long names.
std::vector<std::string> given_options(const CLI::App& cmd) {
  std::vector<std::string> given;
  for (const CLI::Option* opt : cmd.get_options())
    if (opt->count() > 0 && !opt->get_positional()) given.push_back(opt->get_name());
  return given;
}

void write_command(const fs::path& state, const std::vector<std::string>& args, const std::string& sha256) {
  std::error_code ec;
  fs::create_directories(state, ec);
  if (ec) throw OutputError("cannot create the state folder " + state.string() + ": " + ec.message());
  const nlohmann::ordered_json j{{"arguments", args}, {"input_sha256", sha256}};
  write_file_atomically(state / "command.json", [&](std::ostream& o) { o << j.dump(2) << "\n"; });
}

// Run's own stages after foliate_mesh (only the same triangulation polls: the others are bounded by the
// leaves' size) start only while nothing stopped the run: an interruption or the memory bound skips them,
// and the leaves are written as they are. True when `stage` is skipped.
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

/// Runs `a`. `stored` is its command for the state folder; with `resume`, the state folder holds it already,
/// and its input must still have the digest `input_sha256`.
int run(RunArgs& a, const std::vector<std::string>& stored, bool resume = false, const std::string& input_sha256 = {}) {
  const auto begin = std::chrono::steady_clock::now();
  if (a.out.empty()) throw UsageError("run: --out DIR is required");
  check_run_args(a, "run");
  check_output_dir(a.out, a.force);  // before the long run, not after
  const fs::path state = state_folder(a.out);
  std::error_code ec;
  if (!resume && fs::exists(state)) {
    if (!a.force) {
      throw OutputError("the state of a run into " + a.out + " that stopped before its end is in " + state.string() +
                        ": continue it with foliate run --resume " + a.out + ", or start anew with --force");
    }
    fs::remove_all(state, ec);
  }
  LoadedInput in = load_input(a.input);
  if (resume && in.sha256 != input_sha256) {
    throw InvalidInput(in.name + " is not the input the run started from (its SHA-256 differs): a run resumes "
                       "only on its own input");
  }
  if (!a.no_checkpoint) {
    if (!resume) write_command(state, stored, in.sha256);
    a.options.checkpoint = {state, resume && has_checkpoint(state)};
  }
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
    try {
      result = foliate_mesh(std::move(in.mesh), a.options, interrupter(), progress);
    } catch (const InvalidInput& e) {
      throw InvalidInput(in.name + ": " + e.what());  // validation does not know the file's name
    }
  } catch (...) {
    // Failed before step 0 (validation, the injection point, the first grid): nothing to resume from.
    if (!resume && !has_checkpoint(state)) fs::remove_all(state, ec);
    throw;
  }
  if (progress && !a.verbosity.verbose) std::cerr << "\n";

  RunOutputOptions out;
  TextureCoords leaf_uv;
  if (a.same_triangulation &&
      !skip_after_stop(result, a.options, "same_triangulation", "same triangulation",
                       "the leaves do not have the input's triangulation (--same-triangulation)")) {
    // The vertices are carried through every flow step, in the small increments the flow made, and come
    // out at the written leaves (as those are, after the containment).
    std::vector<int> kept;
    const std::vector<SurfaceMesh> leaves = step_leaves(result, kept);
    SameTriangulationOptions st_options;
    st_options.interrupter = &interrupter();
    SameTriangulation st;
    try {
      st = project_same_triangulation(result.input, leaves, result.injection_point, st_options, kept);
    } catch (const Interrupted& e) {
      result.stop = {StopReason::Interrupted, "same_triangulation", e.what(), {}};
      record_skipped(result, "same_triangulation",
                     "the leaves do not have the input's triangulation (--same-triangulation)");
    }
    nlohmann::ordered_json fit = nlohmann::ordered_json::array();
    for (std::size_t k = 0; k < st.leaves.size(); ++k) {
      if (st.fit[k].flipped > 0 && !a.verbosity.quiet) {
        std::cerr << "foliate: warning: same triangulation: leaf " << k << " has " << st.fit[k].flipped
                  << " flipped triangles that the untangling did not remove\n";
      }
      result.leaves[k].mesh = st.leaves[k];
      result.leaves[k].volume = enclosed_volume(st.leaves[k]);
      fit.push_back({{"index", k},
                     {"max_distance", st.fit[k].max_distance},
                     {"mean_distance", st.fit[k].mean_distance},
                     {"flipped", st.fit[k].flipped},
                     {"degenerate", st.fit[k].degenerate},
                     {"untangled_vertices", st.fit[k].untangled_vertices},
                     {"contained_vertices", st.fit[k].contained_vertices},
                     {"containment_move", st.fit[k].containment_move}});
    }
    if (!st.leaves.empty()) {
      nlohmann::ordered_json extra;
      extra["same_triangulation"] = {{"nesting_violations", st.nesting_violations},
                                     {"non_nested", st.non_nested},
                                     {"fit", fit}};
      out.extra_report_json = extra.dump();
    }
    if (!in.uv.face.empty() && !st.leaves.empty()) {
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
  const FlowResult& f = result.flow;
  // A run that stopped before its end keeps its state for --resume; a finished one needs it no more.
  const bool keep_state = !a.no_checkpoint && has_checkpoint(state) &&
                          (result.stop.stopped() || f.stop_reason == StopReason::MaxSteps ||
                           f.stop_reason == StopReason::TimeBudget);
  out.extra_files = [&, write_extra = out.extra_files](const fs::path& staging) {
    write_extra(staging);
    if (keep_state) link_checkpoint(state, staging / "state");
  };
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  try {
    write_run(a.out, result, a.options, out, total);
  } catch (const Error&) {
    // A state that DIR would have kept lets --resume write the run again (after a full disk, say).
    if (!keep_state) fs::remove_all(state, ec);
    throw;
  }
  if (!a.no_checkpoint) fs::remove_all(state, ec);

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
    std::cerr << "foliate: " << result.stop.error << "; the leaves computed so far are written"
              << (keep_state ? " (continue with foliate run --resume " + a.out + ")" : std::string()) << "\n";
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

/// foliate run --resume DIR: the stored command again, with this command's limits and verbosity, from the
/// state beside DIR (a run that was killed, or is being resumed) or in DIR/state (a run that stopped).
int resume(RunArgs& a, const std::vector<std::string>& given) {
  for (const std::string& g : given) {
    if (g != "--resume" && !named(kGivenAnew, g)) {
      throw UsageError("run: --resume continues a run with its own input and options: only --max-steps, "
                       "--time-budget, --max-memory, --quiet and --verbose may be given with it, not " + g);
    }
  }
  if (!a.input.empty()) throw UsageError("run: --resume takes the input of the run it continues: give no INPUT");
  const fs::path beside = state_folder(a.resume), inside = fs::path(a.resume) / "state";
  fs::path from;
  if (fs::exists(beside / "command.json")) {
    from = beside;
  } else if (fs::exists(inside / "command.json")) {
    from = inside;
  } else {
    throw InputUnreadable(a.resume + " holds no run to resume: a run keeps its state in DIR/state when it stops "
                          "before its end (interrupted, --max-steps, --time-budget, --max-memory), and beside DIR, "
                          "in " + beside.string() + ", while it runs");
  }
  std::ifstream file(from / "command.json");
  nlohmann::json j;
  RunArgs b;
  try {
    file >> j;
    const std::vector<std::string> args = j.at("arguments").get<std::vector<std::string>>();
    CLI::App parser;
    parser.add_option("input", b.input);
    add_run_options(parser, b);
    parser.parse(std::vector<std::string>(args.rbegin(), args.rend()));  // CLI11 takes them last first
  } catch (const std::exception& e) {
    throw InvalidInput((from / "command.json").string() + " is not a stored run command: " + e.what());
  }
  if (from == inside) link_checkpoint(inside, beside);  // the resumed run stores its states beside DIR
  b.out = a.resume;
  b.force = true;  // DIR is the stopped run's, replaced once the resumed run is written
  b.verbosity = a.verbosity;
  b.options.flow.max_steps = a.options.flow.max_steps;
  b.options.flow.time_budget_s = a.options.flow.time_budget_s;
  b.options.max_memory_mb = a.options.max_memory_mb;
  return run(b, {}, true, j.value("input_sha256", std::string()));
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
               "Give every leaf the input's connectivity by projecting its vertices through every flow step, keeping "
               "the written leaves (Section 2.7); with an "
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
  cmd->add_option("--out", a->out, "Output folder (created; refused if it exists and is not empty); required but with --resume");
  cmd->add_flag("--force", a->force, "Replace an existing output folder once the new run is complete");
  cmd->add_option("--resume", a->resume,
                  "Continue the run into this folder that stopped before its end (interrupted, killed, --max-steps, "
                  "--time-budget, --max-memory) from its last completed flow step, with its own input and options, "
                  "to the leaves an uninterrupted run gives; only the limits and the verbosity may be given anew");
  cmd->add_flag("--no-checkpoint", a->no_checkpoint,
                "Store no flow state while running (by default the state after every step is kept beside --out, "
                "and in --out/state when the run stops before its end): the run cannot be resumed");
  add_run_options(*cmd, *a);
  cmd->add_flag("--quiet,-q", a->verbosity.quiet, "No progress or summary on stderr");
  cmd->add_flag("--verbose,-v", a->verbosity.verbose, "One progress line per step on stderr, even when it is not a terminal");
  cmd->callback([a, cmd, &exit_code] {
    exit_code = a->resume.empty() ? run(*a, stored_arguments(*cmd, *a)) : resume(*a, given_options(*cmd));
  });
}

}  // namespace foliate::cli
