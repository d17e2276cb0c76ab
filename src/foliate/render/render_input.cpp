#include "foliate/render/render_input.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "foliate/core/errors.hpp"

namespace foliate {
namespace {

void require_finite(const SurfaceMesh& mesh, const std::string& what) {
  for (const Vec3& p : mesh.vertices)
    if (!p.allFinite()) throw UsageError(what + " has a non-finite vertex");
  const int n = static_cast<int>(mesh.vertices.size());
  for (const Face& f : mesh.faces)
    for (int i : f)
      if (i < 0 || i >= n) throw UsageError(what + " has a face index out of range");
}

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", std::abs(x) < 5e-13 ? 0.0 : x);
  return buf;
}

}  // namespace

void validate_render_input(const RenderInput& in) {
  if (in.parameters.size() != in.leaves.size())
    throw UsageError("render: " + std::to_string(in.leaves.size()) + " leaves but " +
                     std::to_string(in.parameters.size()) + " leaf parameters");
  for (double t : in.parameters)
    if (!std::isfinite(t) || t < 0.0 || t > 1.0)
      throw UsageError("render: a leaf parameter is outside [0,1]");
  if (!in.injection_point.allFinite()) throw UsageError("render: the injection point is not finite");
  require_finite(in.input, "render: the input mesh");
  for (std::size_t i = 0; i < in.leaves.size(); ++i)
    require_finite(in.leaves[i], "render: leaf " + std::to_string(i));
}

Plane parse_plane(const std::string& text, const Vec3& through) {
  if (text == "x" || text == "y" || text == "z") {
    const int axis = text[0] - 'x';
    Plane plane;
    plane.normal = Vec3::Unit(axis);
    plane.offset = -through[axis];
    return plane;
  }
  std::istringstream in(text);
  double c[4];
  for (int i = 0; i < 4; ++i) {
    if (!(in >> c[i])) throw UsageError("plane '" + text + "': expected x, y, z or a,b,c,d");
    if (i < 3) {
      char comma = 0;
      if (!(in >> comma) || comma != ',')
        throw UsageError("plane '" + text + "': expected x, y, z or a,b,c,d");
    }
  }
  in >> std::ws;
  if (!in.eof()) throw UsageError("plane '" + text + "': trailing text");
  const Vec3 n(c[0], c[1], c[2]);
  const double len = n.norm();
  if (!std::isfinite(len) || !std::isfinite(c[3]) || len == 0.0)
    throw UsageError("plane '" + text + "': the normal (a,b,c) must be finite and non-zero");
  Plane plane;
  plane.normal = n / len;
  plane.offset = c[3] / len;
  return plane;
}

std::string describe_plane(const Plane& plane) {
  for (int axis = 0; axis < 3; ++axis) {
    if (std::abs(std::abs(plane.normal[axis]) - 1.0) < 1e-12) {
      const double at = -plane.offset / plane.normal[axis];
      return std::string(1, static_cast<char>('x' + axis)) + " = " + number(at);
    }
  }
  auto term = [](double c, const char* name) { return (c < 0 ? " - " : " + ") + number(std::abs(c)) + name; };
  return number(plane.normal.x()) + "x" + term(plane.normal.y(), "y") + term(plane.normal.z(), "z") +
         term(plane.offset, "") + " = 0";
}

}  // namespace foliate
