#pragma once
// The injection point: where the flow's source sits, and so the point the leaves shrink to
// (paper, Section 1.2; method notes, 1.1). It must lie strictly inside the solid, and deep inside:
// normalization puts it at the origin and inversion maps a surface point at normalized distance rho to
// radius 1/rho, stretching lengths there by 1/rho^2, so a point near the surface blows the inverted
// domain up and wastes its resolution.
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

struct InjectionOptions {
  /// Grid cells along the longest bounding-box side for the search; doubled (twice at most) when no
  /// cell centre falls inside a very thin solid.
  int grid_resolution = 64;
};

/// True when p lies strictly inside the closed mesh: |generalized winding number| > 1/2 (Jacobson et al.
/// 2013), so either orientation works and no ray can graze an edge. O(faces). Points on the surface
/// may go either way: check_injection_point rejects them by distance.
bool is_inside(const SurfaceMesh& mesh, const Vec3& p);

/// Unsigned distance from p to the nearest point of any face (exact point-triangle distance). O(faces).
double distance_to_surface(const SurfaceMesh& mesh, const Vec3& p);

/// The default injection point: an interior point (approximately) farthest from the surface, i.e. the
/// centre of a largest inscribed ball. Grid cells are classified inside/outside by exact-rule scanline
/// winding numbers, the distance to the surface is evaluated (AABB tree) at inside cells, and the best
/// cells are refined by a compass search that never steps farther than the current distance, so it
/// cannot leave the solid. Throws InvalidInput when no grid cell lies inside (a sheet thinner than the
/// finest grid); the mesh should have passed validate().
Vec3 default_injection_point(const SurfaceMesh& mesh, const InjectionOptions& options = {});

/// Throws InvalidInput naming the point and the mesh's bounding box when p is not finite, outside the
/// mesh, or on the surface (closer than 1e-6 * bounding-box diagonal).
void check_injection_point(const SurfaceMesh& mesh, const Vec3& p);

}  // namespace foliate
