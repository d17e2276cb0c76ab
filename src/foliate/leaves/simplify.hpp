#pragma once
// Leaves at a face budget (an addition to the paper): every written leaf is decimated to about N faces
// (CGAL's edge collapse with Garland-Heckbert quadrics) while consecutive leaves keep nesting. A level-set
// leaf has about 200k faces; its neighbours are a few percent of the diagonal away almost everywhere, but
// nearly touch in slow regions (crevices) and, after the containment, where a leaf was clipped (the gap,
// 1e-4 of the diagonal). So each leaf is first decimated freely; only the leaves of a pair that then crosses
// are decimated again with every collapse bounded by the local clearance to their unsimplified neighbours,
// and a leaf whose pair still crosses is written unsimplified.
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
  /// How the leaf was decimated: "none" (it had at most target_faces faces), "free" (to the budget, its pairs
  /// nest), "bounded" (a free decimation crossed a neighbour: decimated again, each collapse bounded by the
  /// clearance; it may stop above the budget), "kept" (the bounded one crossed too: the leaf is unsimplified).
  std::string mode = "none";
  int faces_before = 0;
  int faces_after = 0;
  /// Symmetric Hausdorff distance (sampled) to the unsimplified leaf, relative to leaf 0's bounding-box diagonal.
  double deviation = 0.0;
  /// Pairs of faces of the decimated leaf that intersect (0 for "none" and "kept"). Where two sheets of one leaf
  /// nearly touch (between fingers) their decimations can meet; that is reported, not a reason to fall back.
  int self_intersections = 0;
};

/// Throws UsageError for a negative target_faces, a positive one below 4 (a tetrahedron), or fewer than one
/// distance sample.
void check_options(const SimplifyOptions& options);

/// Decimates every leaf of `leaves_outer_to_inner` with more than target_faces faces (none when it is 0).
/// Pairs (k, k + 1) are checked with metrics/nesting.hpp's exact test on every vertex; the leaves of a
/// crossing pair fall back as LeafSimplification::mode says, until no pair that nested before the decimation
/// crosses (a pair that crossed before is left to the report's nesting figures). Bounded collapses keep the
/// new triangles (at samples) within 0.4 of the clearance, the distance from the closest point of the
/// unsimplified leaf to its unsimplified neighbours, so that two bounded leaves do not meet (each stays nearer
/// its own leaf than the other's). Throws UsageError (check_options), Interrupted when `interrupter` asks.
/// One entry per leaf.
std::vector<LeafSimplification> simplify_leaves(std::vector<SurfaceMesh>& leaves_outer_to_inner,
                                                const SimplifyOptions& options, Interrupter& interrupter);

}  // namespace foliate
