#include "foliate/pipeline/inspect.hpp"

#include <nlohmann/json.hpp>

#include "foliate/inversion/inversion.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/metrics/shape.hpp"
#include "foliate/pipeline/report.hpp"

namespace foliate {
namespace {

nlohmann::ordered_json vec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

std::string inspect_json(SurfaceMesh mesh, const InspectOptions& options, const std::string& input_name,
                         Interrupter& interrupter) {
  const ValidationReport report = validate_or_repair(mesh, options.validation, options.repair, interrupter);
  Vec3 c;
  if (options.injection_point) {
    c = *options.injection_point;
    check_injection_point(mesh, c);
  } else {
    c = default_injection_point(mesh, options.injection);
  }
  const Frame frame = make_frame(mesh, c);
  const SurfaceMesh inv = to_inverted(mesh, frame);
  const BoundingBox ib = bounding_box(inv);
  const RadialExtent r = radial_extent(inv, Vec3::Zero());

  nlohmann::ordered_json j;
  if (!input_name.empty()) j["input"] = input_name;
  j["valid"] = true;
  j["repairs"] = report.repairs;
  if (!report.repair.method.empty()) j["input_repair"] = nlohmann::ordered_json::parse(repair_json(report.repair));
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
  j["injection_depth"] = distance_to_surface(mesh, c);
  j["frame"] = {{"center", vec(frame.center)}, {"scale", frame.scale}};
  j["inverted_domain"] = {{"bounding_box", {{"min", vec(ib.min)}, {"max", vec(ib.max)}}},
                          {"diameter", ib.diagonal()},
                          {"min_radius", r.min},
                          {"max_radius", r.max},
                          {"volume", enclosed_volume(inv)}};
  return j.dump(2);
}

}  // namespace foliate
