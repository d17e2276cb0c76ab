// foliate map: a volumetric map between two inputs with the same connectivity (paper, Section 4.2), through
// their same-triangulation leaves (Section 2.7). Writes both leaf sequences, the mapped points and map.json.
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>

#include "backend_flags.hpp"
#include "cli.hpp"
#include "foliate/core/atomic_file.hpp"
#include "foliate/core/errors.hpp"
#include "foliate/mapping/deformation.hpp"
#include "foliate/mapping/leaf_field.hpp"
#include "foliate/mapping/point_file.hpp"
#include "foliate/mapping/same_triangulation.hpp"
#include "foliate/mapping/volume_map.hpp"
#include "foliate/input/io.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/metrics/nesting.hpp"
#include "foliate/pipeline/report.hpp"

namespace foliate::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct MapArgs {
  std::string a, b, out, injection_a, injection_b, points;
  int leaves = 10;
  int probes = 2000;
  double field_voxel = 0.0;
  bool force = false;
  Verbosity verbosity;
  FoliationOptions options;
};

struct Shape {
  SurfaceMesh mesh;
  std::string name;
  TextureCoords uv;  ///< face empty when the input has no texture coordinates
  fs::path folder;   ///< where the input's material library is resolved
};

// A mesh file (keeping its OBJ texture coordinates), an embedded shape, or "deform:AMOUNT": the first input
// deformed in code (mapping/deformation.hpp), to make a second pose with the same connectivity.
Shape load_shape(const std::string& path, const Shape* first) {
  Shape s;
  s.name = path;
  if (path.rfind("deform:", 0) == 0) {
    if (!first) throw UsageError("map: deform:AMOUNT names a deformation of A, so it can only be B");
    double amount = 0;
    try {
      amount = std::stod(path.substr(7));
    } catch (const std::exception&) {
      throw UsageError("map: expected deform:AMOUNT with a number, got '" + path + "'");
    }
    s.mesh = smooth_deformation(first->mesh, amount);
    s.uv = first->uv;
    s.folder = first->folder;
    return s;
  }
  if (path.empty() || path.rfind("builtin:", 0) == 0) {
    LoadedInput in = load_input(path);
    s.mesh = std::move(in.mesh);
    s.name = in.name;
    return s;
  }
  s.mesh = read_mesh(path, &s.uv);
  s.folder = fs::path(path).parent_path();
  return s;
}

json fit_json(const SameTriangulation& st) {
  json steps = json::array();
  double worst_max = 0, worst_mean = 0;
  int flipped = 0, degenerate = 0, fallbacks = 0;
  for (const LeafFit& f : st.fit) {
    steps.push_back({{"max_distance", f.max_distance}, {"mean_distance", f.mean_distance}, {"flipped", f.flipped},
                     {"degenerate", f.degenerate}, {"ray_fallbacks", f.ray_fallbacks},
                     {"untangled_vertices", f.untangled_vertices}, {"contained_vertices", f.contained_vertices},
                     {"containment_move", f.containment_move}});
    worst_max = std::max(worst_max, f.max_distance);
    worst_mean = std::max(worst_mean, f.mean_distance);
    flipped = std::max(flipped, f.flipped);
    degenerate = std::max(degenerate, f.degenerate);
    fallbacks += f.ray_fallbacks;
  }
  return {{"worst_max_distance", worst_max}, {"worst_mean_distance", worst_mean}, {"worst_flipped", flipped},
          {"worst_degenerate", degenerate}, {"ray_fallbacks", fallbacks}, {"per_step", steps}};
}

// Interior probe points of A (uniform in its bounding box, kept when inside), for the undefinedness figures
// when no point file is given. Deterministic.
std::vector<Vec3> probe_points(const LayeredVolume& a, int count) {
  const BoundingBox box = bounding_box(a.leaves().front());
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> p;
  for (int tries = 0; int(p.size()) < count && tries < 200 * count; ++tries) {
    const Vec3 q = box.min + (box.max - box.min).cwiseProduct(Vec3(u(rng), u(rng), u(rng)));
    if (a.inside(q)) p.push_back(q);
  }
  return p;
}

void write_leaves(const fs::path& dir, const fs::path& final_dir, const LayeredVolume& v, const Shape& s) {
  fs::create_directories(dir);
  const bool textured = !s.uv.face.empty() && s.uv.face.size() == v.leaves().front().faces.size();
  const TextureCoords uv = textured ? texture_for_folder(s.uv, s.folder, final_dir) : TextureCoords{};
  for (int k = 0; k < v.leaf_count(); ++k) {
    write_mesh(dir / leaf_file_name(k, "obj"), v.leaves()[k], textured ? &uv : nullptr);
  }
}

json shape_json(const Shape& s, const Foliation& f, const SameTriangulation& st, const LayeredVolume& v) {
  return {{"input", s.name},
          {"textured", !s.uv.face.empty()},
          {"injection_point", {f.injection_point.x(), f.injection_point.y(), f.injection_point.z()}},
          {"flow_steps", int(f.flow.steps.size()) - 1},
          {"converged", f.flow.converged},
          {"stop_reason", to_string(f.flow.stop_reason)},
          {"final_sphericity", f.metrics.final_sphericity},
          {"flow_nesting_violations", f.metrics.nesting_violations},
          {"last_volume_fraction", volume_fractions(st.leaves).back()},
          {"same_triangulation", fit_json(st)},
          {"matched_volume_fractions", volume_fractions(v.leaves())},
          {"matched_nesting_violations", nesting_violations(v.leaves())}};
}

int run_map(MapArgs& a) {
  const auto begin = std::chrono::steady_clock::now();
  if (a.out.empty()) throw UsageError("map: --out DIR is required");
  if (a.leaves < 2) throw UsageError("map: --leaves must be at least 2");
  if (a.field_voxel < 0) throw UsageError("map: --field must be a voxel size > 0");
  check_output_dir(a.out, a.force);
  const Shape sa = load_shape(a.a, nullptr);
  const Shape sb = load_shape(a.b, &sa);
  if (sa.mesh.faces != sb.mesh.faces || sa.mesh.vertices.size() != sb.mesh.vertices.size()) {
    throw InvalidInput("map: A and B must have the same connectivity (same vertex count and faces), e.g. two "
                       "poses of one mesh");
  }
  const std::vector<Vec3> user_points = a.points.empty() ? std::vector<Vec3>{} : read_points_xyz(a.points);

  // Every flow step becomes a leaf: the projection then moves in small increments (fewer folds), and the
  // matched leaves are interpolated at exact volume fractions afterwards.
  const FoliationOptions options = every_step_leaves(a.options);
  auto foliate_one = [&](const Shape& s, const std::string& injection, const std::string& label) {
    FoliationOptions o = options;
    if (!injection.empty()) o.injection_point = parse_point(injection);
    const StepCallback progress = make_progress(a.verbosity, o.flow, label + " " + o.backend);
    Foliation f = foliate_mesh(s.mesh, o, interrupter(), progress);
    if (progress && !a.verbosity.verbose) std::cerr << "\n";
    if (f.stop.reason == StopReason::Interrupted) throw Interrupted("map: interrupted while foliating " + label);
    if (f.stop.reason == StopReason::MaxMemory) throw ResourceError("map: foliating " + label + ": " + f.stop.error);
    if (f.input.faces != s.mesh.faces) {
      throw InvalidInput("map: validation repaired " + label + " and changed its faces; repair it first");
    }
    return f;
  };
  const Foliation fa = foliate_one(sa, a.injection_a, "A");
  const Foliation fb = foliate_one(sb, a.injection_b, "B");

  SameTriangulationOptions st_options;
  st_options.check_nesting = false;  // checked on the matched leaves, which are the ones written
  st_options.fit_samples = 5000;
  auto project = [&](const Foliation& f) {
    std::vector<SurfaceMesh> leaves;
    for (const Leaf& l : f.leaves) leaves.push_back(l.mesh);
    return project_same_triangulation(f.input, leaves, f.injection_point, st_options);
  };
  const SameTriangulation sta = project(fa);
  const SameTriangulation stb = project(fb);
  const VolumeMap map = make_volume_map(sta, fa.injection_point, stb, fb.injection_point, a.leaves);

  const bool probing = user_points.empty();
  const std::vector<Vec3> points = probing ? probe_points(map.a, a.probes) : user_points;
  const MapResult mapped = map_points(map.a, map.b, points);

  const fs::path out(a.out);
  const int defined = int(points.size()) - [&] {
    int n = 0;
    for (const auto& [reason, count] : mapped.undefined) n += count;
    return n;
  }();
  json report;
  double total = 0.0;
  // Everything goes to a staging folder that replaces `out` only once complete (core/atomic_file.hpp).
  write_folder_atomically(out, [&](const fs::path& staging) {
    write_leaves(staging / "a", out / "a", map.a, sa);
    write_leaves(staging / "b", out / "b", map.b, sb);
    if (probing) {
      write_points_xyz(staging / "probe_a.xyz", points);
      write_points_xyz(staging / "probe_b.xyz", mapped.points);
    } else {
      write_points_xyz(staging / "mapped.xyz", mapped.points);
    }
    json fields = json::object();
    if (a.field_voxel > 0) {
      LeafFieldGridOptions g;
      g.voxel_size = a.field_voxel;
      const Stats fa_stats = write_leaf_field_vdb(staging / "a" / "field.vdb", LeafField(map.a.leaves(), fa.injection_point), g);
      const Stats fb_stats = write_leaf_field_vdb(staging / "b" / "field.vdb", LeafField(map.b.leaves(), fb.injection_point), g);
      fields = {{"voxel_size", a.field_voxel},
                {"a_active_voxels", fa_stats.counts.at("field_active_voxels")},
                {"b_active_voxels", fb_stats.counts.at("field_active_voxels")}};
    }
    total = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    report = {
        {"schema", 1},
        {"command", "map"},
        {"backend", options.backend},
        {"leaves", a.leaves},
        {"volume_fractions", map.fractions},
        {"a", shape_json(sa, fa, sta, map.a)},
        {"b", shape_json(sb, fb, stb, map.b)},
        {"points", {{"source", probing ? "probe" : a.points},
                    {"count", points.size()},
                    {"defined", defined},
                    {"undefined", mapped.undefined},
                    {"ambiguous", mapped.ambiguous},
                    {"outside_target", mapped.outside_target}}},
        {"field", fields},
        {"seconds", total}};
    write_file_atomically(staging / "map.json", [&](std::ostream& os) { os << report.dump(2) << "\n"; });
  });

  if (!a.verbosity.quiet) {
    std::cerr << "foliate map: " << a.leaves << " matched leaves in " << a.out << "; A " << fa.flow.steps.size() - 1
              << " steps, B " << fb.flow.steps.size() - 1 << " steps; nesting violations A "
              << report["a"]["matched_nesting_violations"] << ", B " << report["b"]["matched_nesting_violations"]
              << "; " << defined << " of " << points.size() << " points mapped";
    for (const auto& [reason, count] : mapped.undefined) std::cerr << ", " << count << " " << reason;
    std::cerr << " (" << total << " s)\n";
  }
  if (fa.flow.stop_reason == StopReason::SolverError || fb.flow.stop_reason == StopReason::SolverError) {
    std::cerr << "foliate map: a flow ended on a solver failure; the map uses the leaves computed so far\n";
    return kSoftware;
  }
  return kOk;
}

}  // namespace

void add_map(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<MapArgs>();
  CLI::App* cmd = app.add_subcommand(
      "map", "Volumetric map between two inputs with the same connectivity (two poses of one mesh): write both "
             "same-triangulation leaf sequences, the mapped points and map.json into --out");
  cmd->add_option("A", a->a, "First input (mesh file or builtin:NAME)")->required();
  cmd->add_option("B", a->b, "Second input with A's connectivity, or deform:AMOUNT for A deformed in code")
      ->required();
  cmd->add_option("--out", a->out, "Output folder (created; refused if it exists and is not empty)")->required();
  cmd->add_flag("--force", a->force, "Replace an existing output folder once the new one is complete");
  cmd->add_option("--backend", a->options.backend, "fem or levelset, used for both inputs")
      ->check(CLI::IsMember({"fem", "levelset"}))
      ->capture_default_str();
  cmd->add_option("--injection-a", a->injection_a, "Injection point x,y,z of A (default: deep interior point)");
  cmd->add_option("--injection-b", a->injection_b, "Injection point x,y,z of B (default: deep interior point)");
  cmd->add_option("--leaves", a->leaves, "Matched leaves, evenly spaced by enclosed volume fraction")
      ->capture_default_str();
  cmd->add_option("--points", a->points, "Points of A to map (.xyz, one 'x y z' per line): writes mapped.xyz");
  cmd->add_option("--probes", a->probes, "Without --points: random interior points of A mapped for the report")
      ->capture_default_str();
  cmd->add_option("--field", a->field_voxel,
                  "Also write each shape's foliation field (a/field.vdb, b/field.vdb) with this voxel size, "
                  "relative to the bounding-box diagonal");
  add_flow_flags(*cmd, a->options);
  add_backend_flags(*cmd, a->options);
  cmd->add_flag("--quiet,-q", a->verbosity.quiet, "No progress or summary on stderr");
  cmd->add_flag("--verbose,-v", a->verbosity.verbose, "One progress line per step on stderr");
  cmd->callback([a, &exit_code] { exit_code = run_map(*a); });
}

}  // namespace foliate::cli
