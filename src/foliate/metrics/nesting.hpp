#pragma once
// Geometric nesting of leaves (never inferred from volumes): two consecutive leaves are nested when
// their surfaces do not intersect (triangle-triangle tests) and the inner one lies inside the outer one.
#include <vector>

#include "foliate/core/progress.hpp"
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

struct NestingOptions {
  /// Vertices of `inner` tested for inside-ness, spread over the whole mesh; 0 tests every vertex.
  int max_samples = 2000;
  /// Also list every outside vertex and every crossing face of `inner` (for repairs that act on them).
  bool list_defects = false;
  /// Polled every few thousand face pairs and vertices (leaves of 10^5 faces take a second); a request to
  /// stop throws foliate::Interrupted. Null: never polled.
  Interrupter* interrupter = nullptr;
};

/// Every vertex, no lists: the exact test the leaf containment needs.
inline constexpr NestingOptions kEveryVertex{0, false, nullptr};

struct NestingCheck {
  bool surfaces_intersect = false;  ///< some triangle of one leaf meets a triangle of the other
  bool inner_inside = true;         ///< every sampled vertex of `inner` is strictly inside `outer`
  int outside_samples = 0;          ///< sampled vertices of `inner` on or outside `outer`
  double outside_depth = 0.0;       ///< largest distance from `outer` of those vertices (0 when none)
  std::vector<int> outside_vertices;  ///< with list_defects: the sampled vertices on or outside `outer`
  std::vector<int> crossing_faces;    ///< with list_defects: faces of `inner` that meet a face of `outer`
  bool nested() const { return !surfaces_intersect && inner_inside; }
};

/// Checks that `inner` is strictly inside `outer` (both closed): no face of one meets a face of the other
/// (exact), and the sampled vertices of `inner` are strictly inside `outer`. The depth says how bad a
/// violation is (a grid-scale crossing of two nearly equal leaves, or a leaf that left its predecessor).
NestingCheck check_nesting(const SurfaceMesh& outer, const SurfaceMesh& inner, const NestingOptions& options = {});

inline bool is_nested(const SurfaceMesh& outer, const SurfaceMesh& inner) {
  return check_nesting(outer, inner).nested();
}

/// check_nesting of every consecutive pair (k, k+1) of `outer_to_inner`, in order.
std::vector<NestingCheck> check_consecutive_nesting(const std::vector<SurfaceMesh>& outer_to_inner);

/// Number of checks that are not nested.
int nesting_violations(const std::vector<NestingCheck>& checks);

/// Number of consecutive pairs (k, k+1) of `outer_to_inner` that are not nested.
inline int nesting_violations(const std::vector<SurfaceMesh>& outer_to_inner) {
  return nesting_violations(check_consecutive_nesting(outer_to_inner));
}

}  // namespace foliate
