#pragma once
// Containment of the written leaves (an addition to the paper): each leaf is clipped to the inside of its
// predecessors, so that consecutive leaves nest strictly even where the flow's discrete free surfaces cross.
// The FEM's leaves cross where consecutive fronts nearly coincide (slow regions, by less than the chords of
// their different triangulations: docs/fem.md, "Nesting"); they are made to nest here by exact Boolean
// operations, after a leaf that intersects itself is replaced by the boundary of the region it encloses once,
// at a measured cost in fidelity.
#include <string>
#include <vector>

#include "foliate/core/progress.hpp"
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

struct ContainmentOptions {
  /// Leaf k is clipped to the inside of leaf j's inward offset by (k - j) * gap, relative to leaf 0's
  /// bounding-box diagonal: strictly inside every predecessor, by at least `gap` inside the previous one.
  double gap = 1e-4;
  /// Samples per surface of the distance between a clipped leaf and the leaf it replaces (metrics/distance).
  int distance_samples = 20000;
  /// Smoothing rounds that may remove a leaf's local folds (self-intersections between nearby faces) before
  /// it is clipped.
  int unfold_rounds = 8;
  /// A leaf that still intersects itself after those rounds is replaced by the boundary of the region it
  /// encloses once (CGAL's autorefinement) if that keeps its genus and components and changes its enclosed volume
  /// by at most this fraction; otherwise it is kept as it is.
  double untangle_volume_tolerance = 0.01;
  /// Flatten the creases such a replacement leaves where the crossed sheets were cut (mesh/measures.hpp's
  /// flatten_folds, kept when the leaf stays free of self-intersections): at a crease with no inward offset
  /// direction the successors' offsets of the leaf cross it.
  bool flatten_untangled = true;
};

struct LeafContainment {
  int cuts = 0;           ///< Boolean intersections applied (0: the leaf already nested)
  bool unfolded = false;  ///< its local folds were smoothed away first
  bool untangled = false; ///< it was replaced by the boundary of the region it encloses (autorefinement) first
  double distance = 0.0;  ///< symmetric Hausdorff distance to the leaf as given, relative to the diagonal
  std::string failure;    ///< why the leaf still crosses its predecessor (it keeps the cuts made); empty if it nests

  /// The leaf was replaced: cut, unfolded or untangled.
  bool changed() const { return cuts > 0 || unfolded || untangled; }
};

/// Throws UsageError for a gap that is not positive, negative unfold_rounds or untangle_volume_tolerance, or
/// fewer than one distance sample.
void check_options(const ContainmentOptions& options);

/// Clips leaves[1..] in order: leaf k, unless already strictly inside leaf k - 1, is intersected with the
/// inward offsets of the *unclipped* leaves k - 1, k - 2, ..., 0 (their vertices moved against
/// mesh/measures.hpp's offset_directions by (k - j) gap), each only where it is not already inside, with CGAL's
/// corefinement (Polygon_mesh_processing::corefine_and_compute_intersection). Offsetting the unclipped leaves
/// keeps the clipped leaves' slivers out of the offsets, and the distance growing with k - j puts the result
/// strictly inside every clipped predecessor. Where that still crosses leaf k - 1 (an offset that crosses its
/// own leaf at a fold or a needle-sharp vertex), the clipping is redone without such offsets. A leaf that
/// needs clipping but intersects itself is first smoothed where it does (local folds); if that does not
/// untangle it, it is replaced by the boundary of the region it encloses once, where that keeps its genus,
/// components and volume; otherwise it cannot be clipped: it is kept and `failure` says so. A clipped leaf of
/// another genus or number of components than the leaf it replaces is not written either (`failure`): the
/// containment never changes a leaf's topology. Leaves that nest are left as they are,
/// leaf 0 is never changed. Throws UsageError for invalid options (check_options), Interrupted when
/// `interrupter` asks. One entry per leaf.
std::vector<LeafContainment> contain_leaves(std::vector<SurfaceMesh>& leaves_outer_to_inner,
                                            const ContainmentOptions& options, Interrupter& interrupter);

}  // namespace foliate
