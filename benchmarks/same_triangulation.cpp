// Same-triangulation leaves (docs/mapping.md): one foliation, then the input's vertices carried to the
// written leaves by each projection, through every flow step or through the written leaves alone. Prints one
// markdown row per variant; docs/mapping.md quotes the table.
#include "foliate/mapping/same_triangulation.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "foliate/core/errors.hpp"
#include "foliate/core/progress.hpp"
#include "foliate/input/io.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/pipeline/foliation.hpp"

namespace foliate {
namespace {

struct Variant {
  const char* name;
  Projection projection;
  bool every_step;
};

int run(int argc, char** argv) {
  CLI::App app{"Same-triangulation transports side by side on one foliation (docs/mapping.md)"};
  std::string input = "builtin:limbs", backend = "fem";
  int leaves = 10;
  std::string only, dump;
  app.add_option("input", input, "Mesh file or builtin:NAME")->capture_default_str();
  app.add_option("--backend", backend, "fem or levelset")->capture_default_str();
  app.add_option("--leaves", leaves, "Written leaves")->capture_default_str();
  app.add_option("--only", only, "Run the variants whose name contains this");
  app.add_option("--dump", dump,
                 "Write each variant's leaves (VARIANT_LEAF.obj) and the flow's (flow_LEAF.obj) here");
  CLI11_PARSE(app, argc, argv);

  SurfaceMesh mesh;
  if (input.rfind("builtin:", 0) == 0) {
    const auto shape = builtin_shape(input.substr(8));
    if (!shape) throw UsageError("no embedded shape " + input);
    mesh = *shape;
  } else {
    mesh = read_mesh(input);
  }
  FoliationOptions options;
  options.backend = backend;
  options.leaves = leaves;
  Interrupter never;
  const auto t0 = std::chrono::steady_clock::now();
  const Foliation f = foliate_mesh(std::move(mesh), options, never);
  std::printf("%s, %s: %d flow steps, %zu leaves, %zu faces, flow and leaves %.0f s, converged %s\n\n",
              input.c_str(), backend.c_str(), int(f.flow.steps.size()), f.leaves.size(), f.input.faces.size(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              f.flow.stop_reason == StopReason::Sphericity ? "yes" : "no");

  // The written leaves, and every flow step with the written leaves at their steps (as `foliate run` does).
  std::vector<SurfaceMesh> written;
  for (const Leaf& l : f.leaves) written.push_back(l.mesh);
  std::vector<int> kept;
  const std::vector<SurfaceMesh> steps = step_leaves(f, kept);
  if (!dump.empty()) {
    std::filesystem::create_directories(dump);
    for (std::size_t k = 0; k < written.size(); ++k)
      write_mesh(dump + "/flow_" + std::to_string(k) + ".obj", written[k]);
  }
  const Variant variants[] = {
      {"closest point, written leaves", Projection::closest_point, false},
      {"closest point, every step", Projection::closest_point, true},
      {"normal ray, every step", Projection::normal_ray, true},
      {"radial, every step", Projection::radial, true},
  };
  std::printf(
      "| transport | fit max | fit mean | flipped (worst leaf) | degenerate (worst leaf) | "
      "pairs not nested | seconds |\n|---|---|---|---|---|---|---|\n");
  for (const Variant& v : variants) {
    if (std::string(v.name).find(only) == std::string::npos) continue;
    SameTriangulationOptions o;
    o.projection = v.projection;
    const auto t = std::chrono::steady_clock::now();
    const SameTriangulation st = v.every_step
                                     ? project_same_triangulation(f.input, steps, f.injection_point, o, kept)
                                     : project_same_triangulation(f.input, written, f.injection_point, o);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    for (std::size_t k = 0; k < st.leaves.size() && !dump.empty(); ++k) {
      write_mesh(dump + "/" + std::to_string(&v - variants) + "_" + std::to_string(k) + ".obj", st.leaves[k]);
    }
    double fit_max = 0, fit_mean = 0;
    int flipped = 0, degenerate = 0;
    for (const LeafFit& l : st.fit) {
      fit_max = std::max(fit_max, l.max_distance);
      fit_mean = std::max(fit_mean, l.mean_distance);
      flipped = std::max(flipped, l.flipped);
      degenerate = std::max(degenerate, l.degenerate);
    }
    std::printf("| %s | %.4f | %.5f | %d | %d (%.2f %%) | %d of %zu | %.1f |\n", v.name, fit_max, fit_mean,
                flipped, degenerate, 100.0 * degenerate / double(f.input.faces.size()), st.nesting_violations,
                st.leaves.size() - 1, seconds);
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace
}  // namespace foliate

int main(int argc, char** argv) {
  try {
    return foliate::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "foliate_same_triangulation: %s\n", e.what());
    return 1;
  }
}
