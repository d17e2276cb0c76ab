#pragma once
// Radial extent and sphericity of a surface about a point (the stopping test, report metrics).
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

struct RadialExtent {
  double min = 0.0, max = 0.0, mean = 0.0;  ///< of |v - center| over the vertices
  /// (max - min) / mean: 0 for a sphere about the center.
  double deviation() const { return mean > 0 ? (max - min) / mean : 0.0; }
};

RadialExtent radial_extent(const SurfaceMesh& mesh, const Vec3& center);

}  // namespace foliate
