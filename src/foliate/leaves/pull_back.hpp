#pragma once
// Nesting of leaves that share one connectivity (same-triangulation leaves, Section 2.7) by moving their
// vertices, where leaves/containment.hpp cuts: a cut would give the leaf a connectivity of its own.
// Projected leaves are chords of the leaves they lie on, so two of them cross where the leaves are closer than
// a chord's sag (slow regions, such as the crevices between hand.off's fingers). Each crossing vertex is pulled
// back towards a small inward offset of its previous position, which cannot reach through thin parts as a push
// along the normal does; a vertex of the previous mesh with no inward offset direction keeps its projection
// (pulling it back copies the fold into this leaf). The price is fit, reported by the caller.
#include <vector>

#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

struct PullBack {
  int moved_vertices = 0;     ///< vertices of `inner` not at their projection any more
  double largest_move = 0.0;  ///< the largest of those moves (absolute)
};

/// Pulls the crossing vertices of `inner` back inside `outer` (same connectivity; `neighbours` its vertex
/// rings), in `rounds` halvings and then rings around what still crosses; `depth` is the absolute offset
/// below `outer` the vertices are pulled towards. Keeps the state with the fewest crossing vertices and faces.
PullBack pull_back_inside(SurfaceMesh& inner, const SurfaceMesh& outer,
                          const std::vector<std::vector<int>>& neighbours, int rounds, double depth);

}  // namespace foliate
