// foliate inspect: validation, repairs, counts, genus, volume, bounding box, injection point and the
// inverted domain's extent, as JSON on stdout.
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "foliate/core/errors.hpp"
#include "foliate/inversion/inversion.hpp"
#include "foliate/input/injection.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/input/validate.hpp"
#include "foliate/metrics/shape.hpp"

namespace foliate::cli {
namespace {

struct InspectArgs {
  std::string input, injection;
  bool no_self_intersection = false;
  bool no_flatten_folds = false;
};

nlohmann::ordered_json vec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

int inspect(const InspectArgs& a) {
  LoadedInput in = load_input(a.input);
  ValidationOptions vopt;
  vopt.check_self_intersections = !a.no_self_intersection;
  vopt.flatten_folds = !a.no_flatten_folds;
  ValidationReport report;
  Vec3 c;
  try {
    report = validate(in.mesh, vopt);
    if (!a.injection.empty()) {
      c = parse_point(a.injection);
      check_injection_point(in.mesh, c);
    } else {
      c = default_injection_point(in.mesh);
    }
  } catch (const InvalidInput& e) {
    throw InvalidInput(in.name + ": " + e.what());  // validation does not know the file's name
  }
  const Frame frame = make_frame(in.mesh, c);
  const SurfaceMesh inv = to_inverted(in.mesh, frame);
  const BoundingBox ib = bounding_box(inv);
  const RadialExtent r = radial_extent(inv, Vec3::Zero());

  nlohmann::ordered_json j;
  j["input"] = in.name;
  j["valid"] = true;
  j["repairs"] = report.repairs;
  j["warnings"] = report.warnings;
  j["vertices"] = report.vertices;
  j["faces"] = report.faces;
  j["components"] = report.components;
  j["genus"] = report.genus;
  j["volume"] = report.volume;
  j["area"] = report.area;
  j["bounding_box"] = {{"min", vec(report.bbox.min)}, {"max", vec(report.bbox.max)},
                       {"diagonal", report.bbox.diagonal()}};
  j["injection_point"] = vec(c);
  j["injection_depth"] = distance_to_surface(in.mesh, c);
  j["frame"] = {{"center", vec(frame.center)}, {"scale", frame.scale}};
  j["inverted_domain"] = {{"bounding_box", {{"min", vec(ib.min)}, {"max", vec(ib.max)}}},
                          {"diameter", ib.diagonal()},
                          {"min_radius", r.min},
                          {"max_radius", r.max},
                          {"volume", enclosed_volume(inv)}};
  std::cout << j.dump(2) << "\n";
  return kOk;
}

}  // namespace

void add_inspect(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* cmd = app.add_subcommand("inspect", "Validate an input and print its measures and the inverted domain as JSON");
  cmd->add_option("input", args->input, "Input mesh (.obj .off .ply .stl); the embedded default shape if omitted");
  cmd->add_option("--injection", args->injection, "Injection point x,y,z in input coordinates (default: deep interior point)");
  cmd->add_flag("--no-self-intersection-check", args->no_self_intersection,
                "Skip the self-intersection test (faster on large meshes; a self-intersecting input then goes unreported)");
  cmd->add_flag("--no-flatten-folds", args->no_flatten_folds,
                "Report the input's flaps folded into the solid without moving them");
  cmd->callback([args, &exit_code] { exit_code = inspect(*args); });
}

}  // namespace foliate::cli
