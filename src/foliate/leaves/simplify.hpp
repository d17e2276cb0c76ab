#pragma once
// Leaves at a face budget (an addition to the paper): every written leaf is decimated to about N faces
// (CGAL's edge collapse with Garland-Heckbert quadrics) while consecutive leaves keep nesting. A level-set
// leaf has about 200k faces; its neighbours are a few percent of the diagonal away almost everywhere, but
// nearly touch in slow regions (crevices) and where the containment clipped a leaf (its gap, 1e-4 of the
// diagonal). So each collapse is accepted only if its new triangles meet neither the leaf's neighbours nor the
// leaf itself: the leaf keeps its detail where they nearly touch and reaches the budget elsewhere.
#include <string>
#include <vector>

#include "foliate/core/progress.hpp"
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

struct SimplifyOptions {
  /// Faces of every leaf after decimation; 0 keeps every face. A leaf with at most this many faces is kept.
  int target_faces = 0;
  /// Samples per surface of the distance between a decimated leaf and the leaf it replaces (metrics/distance).
  int distance_samples = 20000;
};

/// What the decimation did to one leaf.
struct LeafSimplification {
  /// How the leaf was decimated: "none" (it had at most target_faces faces), "decimated" (every collapse that
  /// keeps its pairs nested and adds no self-intersection was made, down to the budget where that allows),
  /// "kept" (the safety net: the exact check found a pair that nested before and crosses after, so the leaf is
  /// written unsimplified).
  std::string mode = "none";
  int faces_before = 0;
  int faces_after = 0;
  /// Symmetric Hausdorff distance (sampled) to the unsimplified leaf, relative to leaf 0's bounding-box diagonal.
  double deviation = 0.0;
  /// Pairs of faces of the decimated leaf that intersect (0 for "none" and "kept"); the decimation makes none,
  /// so any are the unsimplified leaf's.
  int self_intersections = 0;
};

/// Throws UsageError for a negative target_faces, a positive one below 4 (a tetrahedron), or fewer than one
/// distance sample.
void check_options(const SimplifyOptions& options);

/// Decimates every leaf of `leaves_outer_to_inner` with more than target_faces faces (none when it is 0),
/// outermost first, each between its written outer neighbour and its unsimplified inner one. A collapse is
/// refused when one of its new triangles meets a neighbour or another face of the leaf (exact predicates), or
/// when a component of the leaf or of a neighbour lies between the faces it removes and the ones it makes.
/// Then pairs (k - 1, k) and (k, k + 1) are checked with metrics/nesting.hpp's exact test on every vertex; a
/// pair that nested before and crosses now leaves leaf k unsimplified ("kept"). A pair that crossed before the
/// decimation is left to the report's nesting figures. Throws UsageError (check_options), Interrupted when
/// `interrupter` asks. One entry per leaf.
std::vector<LeafSimplification> simplify_leaves(std::vector<SurfaceMesh>& leaves_outer_to_inner,
                                                const SimplifyOptions& options, Interrupter& interrupter);

}  // namespace foliate
