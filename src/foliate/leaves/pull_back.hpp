#pragma once
// Nesting of leaves that share one connectivity (same-triangulation leaves, Section 2.7) by moving their
// vertices, where leaves/containment.hpp cuts: a cut would give the leaf a connectivity of its own.
// The projected leaf's triangles are chords of the leaf it was projected on, and so are the previous
// projected leaf's: where two leaves are closer than a chord's sag (slow regions such as the crevices between
// hand.off's fingers, where the early leaves hug the input) the coarse meshes cross although the leaves nest.
// Each vertex involved in a crossing (outside the previous mesh, or on a triangle that meets it) is pulled
// back from its projection x_raw towards y = p - depth dir, just inside its previous position p:
// x = s x_raw + (1 - s) y, s halved each round it is involved and 0 from the last round on, after which the
// rings around the remaining crossings follow. At s = 0 a whole neighbourhood is a small offset of the
// previous mesh, which lies inside it. Pulling back never reaches through thin parts, unlike pushes along the
// normal (measured on hand.off: pushes deep enough to clear the crevices went through the fingers, and were
// undone). The price is fit: a pulled-back region lags behind its leaf (reported as the fit distance). At a
// fold of the previous mesh (a vertex with no valid direction: hand.off's own sliver pair at vertex 1185) no
// offset is inside it, and pulling the vertex back would copy the fold into this leaf, where it makes the next
// pair cross as well; such a vertex keeps its projection. (Moving it onto a neighbour's offset instead was
// tried and crossed more.) The state with the fewest defects is kept.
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
