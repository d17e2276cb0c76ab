#pragma once
// A smooth deformation for making a second pose of a mesh in code (same connectivity), to try the volumetric
// map without a second scan: a twist about the bounding box's vertical axis, a bend and a stretch.
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

/// `amount` 0 is the identity; about 0.3 is a clear but tame pose. The map is a diffeomorphism of space for
/// |amount| <= 0.5 (orientation kept, Jacobian determinant 1 + 0.2 amount): leaves stay nested, faces
/// stay outward.
SurfaceMesh smooth_deformation(const SurfaceMesh& mesh, double amount);

}  // namespace foliate
