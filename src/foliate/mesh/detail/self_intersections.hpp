#pragma once
// Bridge to CGAL's self-intersection test, so that only one translation unit of the mesh stage
// compiles the CGAL templates. Internal to the mesh stage.
#include <vector>

#include "foliate/core/progress.hpp"
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate::detail {

struct SelfIntersections {
  long pairs = 0;  ///< pairs of distinct faces that intersect other than in their shared vertices/edge
  int example_first = -1;  ///< one intersecting pair (face indices), -1 when none
  int example_second = -1;
};

/// All intersecting face pairs of a closed, manifold, consistently oriented triangle mesh
/// (CGAL::Polygon_mesh_processing::self_intersections on a Surface_mesh<Epick::Point_3>; exact predicates).
/// Throws InvalidInput if the faces do not form a manifold CGAL Surface_mesh, and Interrupted when
/// `interrupter` (polled every few thousand point reads) asks to stop.
SelfIntersections find_self_intersections(const SurfaceMesh& mesh, Interrupter* interrupter = nullptr);

/// The faces of `mesh` in an intersecting pair (as find_self_intersections counts them), ascending, from at
/// most `max_pairs` pairs: where a surface moved through itself.
std::vector<int> self_intersecting_faces(const SurfaceMesh& mesh, long max_pairs,
                                         Interrupter* interrupter = nullptr);

}  // namespace foliate::detail
