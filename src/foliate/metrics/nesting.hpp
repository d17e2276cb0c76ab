#pragma once
// Geometric nesting of leaves (never inferred from volumes): two consecutive leaves are nested when
// their surfaces do not intersect (triangle-triangle tests) and the inner one lies inside the outer one.
#include <vector>

#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

struct NestingCheck {
  bool surfaces_intersect = false;  ///< some triangle of one leaf meets a triangle of the other
  bool inner_inside = true;         ///< every sampled vertex of `inner` is strictly inside `outer`
  int outside_samples = 0;          ///< sampled vertices of `inner` on or outside `outer`
  double outside_depth = 0.0;       ///< largest distance from `outer` of those vertices (0 when none)
  bool nested() const { return !surfaces_intersect && inner_inside; }
};

/// Checks that `inner` is strictly inside `outer` (both closed). Up to `max_samples` vertices of `inner`,
/// spread over the whole mesh, are tested for inside-ness; the depth says how bad a violation is (a
/// grid-scale crossing of two nearly equal leaves, or a leaf that left its predecessor).
NestingCheck check_nesting(const SurfaceMesh& outer, const SurfaceMesh& inner, int max_samples = 2000);

inline bool is_nested(const SurfaceMesh& outer, const SurfaceMesh& inner) {
  return check_nesting(outer, inner).nested();
}

/// Everything of `inner` that keeps it from lying strictly inside `outer`, checked on every vertex and
/// face (no sampling): vertices on or outside `outer`, and faces that meet a face of `outer`.
struct NestingDefects {
  std::vector<int> outside_vertices;
  std::vector<int> crossing_faces;
  bool empty() const { return outside_vertices.empty() && crossing_faces.empty(); }
};
NestingDefects nesting_defects(const SurfaceMesh& outer, const SurfaceMesh& inner);

/// check_nesting of every consecutive pair (k, k+1) of `outer_to_inner`, in order.
std::vector<NestingCheck> check_consecutive_nesting(const std::vector<SurfaceMesh>& outer_to_inner);

/// Number of checks that are not nested.
int nesting_violations(const std::vector<NestingCheck>& checks);

/// Number of consecutive pairs (k, k+1) of `outer_to_inner` that are not nested.
inline int nesting_violations(const std::vector<SurfaceMesh>& outer_to_inner) {
  return nesting_violations(check_consecutive_nesting(outer_to_inner));
}

}  // namespace foliate
