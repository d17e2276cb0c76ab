#include "cli.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "foliate/core/errors.hpp"
#include "foliate/core/sha256.hpp"
#include "foliate/input/io.hpp"
#include "foliate/mesh/shapes.hpp"

namespace foliate::cli {

LoadedInput load_input(const std::string& path) {
  if (path.empty() || path == "builtin:default") return {make_default_shape(), "builtin:default", {}, {}};
  if (path.rfind("builtin:", 0) == 0) {
    if (std::optional<SurfaceMesh> shape = builtin_shape(path.substr(8))) return {std::move(*shape), path, {}, {}};
    std::string names;
    for (const std::string& n : builtin_shape_names()) names += (names.empty() ? "builtin:" : ", builtin:") + n;
    throw UsageError("unknown embedded shape '" + path + "' (" + names + ")");
  }
  LoadedInput in;
  in.name = path;
  in.mesh = read_mesh(path, &in.uv);
  in.sha256 = file_sha256(path);
  return in;
}

Vec3 parse_point(const std::string& text) {
  Vec3 p;
  std::istringstream in(text);
  char c1 = 0, c2 = 0;
  std::string rest;
  if (!(in >> p.x() >> c1 >> p.y() >> c2 >> p.z()) || c1 != ',' || c2 != ',' || (in >> rest) || !p.allFinite()) {
    throw UsageError("expected a point as x,y,z, got '" + text + "'");
  }
  return p;
}

FlagInterrupter& interrupter() {
  static FlagInterrupter flag;
  return flag;
}

StepCallback make_progress(const Verbosity& v, const FlowOptions& flow, const std::string& label) {
  const bool tty = isatty(STDERR_FILENO);
  if (v.quiet || (!tty && !v.verbose)) return {};
  struct State {
    std::chrono::steady_clock::time_point begin = std::chrono::steady_clock::now();
    double first_sphericity = 0;
  };
  auto state = std::make_shared<State>();
  const double tol = flow.sphericity_tolerance;
  const int max_steps = flow.max_steps;
  const bool bar = tty && !v.verbose;
  return [=](const FlowStep& s) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - state->begin).count();
    if (s.step == 0) state->first_sphericity = s.sphericity;
    // Progress: the sphericity deviation falls roughly geometrically, so measure it in log scale; the step cap
    // bounds it from the other side.
    double frac = double(s.step) / max_steps;
    if (state->first_sphericity > tol && s.sphericity > 0) {
      frac = std::max(frac, std::log(state->first_sphericity / s.sphericity) / std::log(state->first_sphericity / tol));
    }
    frac = std::clamp(frac, 0.0, 1.0);
    const double eta = frac > 0.02 ? elapsed * (1 - frac) / frac : 0;
    char line[200];
    if (bar) {
      const int width = 30, filled = int(frac * width);
      std::snprintf(line, sizeof line, "\r%s [%-*s] step %d  sphericity %.3g  %.1fs  ETA %.0fs   ", label.c_str(),
                    width, std::string(filled, '#').c_str(), s.step, s.sphericity, elapsed, eta);
    } else {
      std::snprintf(line, sizeof line, "%s step %d time %.3g injected %.4g volume %.4g sphericity %.4g  %.1fs\n",
                    label.c_str(), s.step, s.time, s.injected_volume, s.inverted_volume, s.sphericity, elapsed);
    }
    std::cerr << line;
    for (const SurgeryEvent& e : s.surgeries) {
      // Its own line, also under the bar: a topology change is worth keeping on screen (paper, Section 2.9).
      std::snprintf(line, sizeof line, "%s%s step %d: surgery (%s), %d degenerate faces, %d removed, %d holes filled, genus %d -> %d\n",
                    bar ? "\n" : "", label.c_str(), e.step, e.criterion.c_str(), e.degenerate_faces, e.faces_removed, e.holes,
                    e.genus_before, e.genus_after);
      std::cerr << line;
    }
    std::cerr << std::flush;
  };
}

}  // namespace foliate::cli
