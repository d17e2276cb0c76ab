#pragma once
// The one triangle-mesh type passed between stages: plain arrays, double precision.
// Inverted coordinates span several orders of magnitude, so float is never enough (method notes, 6).
// Stages that need a halfedge structure (CGAL) build one inside their own .cpp.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

namespace foliate {

using Vec3 = Eigen::Vector3d;
using Face = std::array<int, 3>;  ///< vertex indices, counter-clockwise seen from outside

struct SurfaceMesh {
  std::vector<Vec3> vertices;
  std::vector<Face> faces;

  bool empty() const { return faces.empty(); }
};

/// Optional per-corner data an input may carry (OBJ texture coordinates), kept aside the geometry.
struct TextureCoords {
  std::vector<Eigen::Vector2d> uv;       ///< the UV table
  std::vector<std::array<int, 3>> face;  ///< per face, three indices into `uv`
  std::string material_library;          ///< `mtllib` of the OBJ, relative to its folder
  std::string material;                  ///< `usemtl` name
};

}  // namespace foliate
