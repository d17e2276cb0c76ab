#pragma once
// What every picture of a foliation is made from: the input boundary, the leaves with their parameter,
// the injection point. Plain data in original coordinates, shared by the PNG sections, the HTML viewer
// and the ParaView series.
#include <string>
#include <vector>

#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

struct RenderInput {
  SurfaceMesh input;                ///< original boundary (drawn in black in sections, grey in the viewer)
  std::vector<SurfaceMesh> leaves;  ///< outermost to innermost, original coordinates
  std::vector<double> parameters;   ///< per leaf, in [0,1] (0 = outermost): the colour-map coordinate
  Vec3 injection_point = Vec3::Zero();
  std::string title;  ///< optional caption
};

/// Throws UsageError unless there is one parameter per leaf, each finite and in [0,1], and every
/// vertex is finite. Each writer calls it first.
void validate_render_input(const RenderInput& in);

/// The plane normal . x + offset = 0, with a unit normal.
struct Plane {
  Vec3 normal = Vec3::UnitZ();
  double offset = 0.0;

  double signed_distance(const Vec3& p) const { return normal.dot(p) + offset; }
};

/// "x", "y" or "z": the axis-aligned plane through `through`; "a,b,c,d": the plane a x + b y + c z + d = 0
/// (normalized). Throws UsageError on any other text or a zero normal.
Plane parse_plane(const std::string& text, const Vec3& through);

/// A short caption of the plane: "z = 0.25" for axis planes, "0.6x + 0.8y + 0z + 0.1 = 0" otherwise.
std::string describe_plane(const Plane& plane);

}  // namespace foliate
