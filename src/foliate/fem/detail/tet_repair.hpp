#pragma once
// Local repair of a tet mesh whose vertices were moved onto a new free surface (paper, Section 2.8): instead
// of regenerating the whole mesh when the move inverts a few tets, those tets are removed (when all their
// vertices lie on the boundary) or their interior vertices relocated. Internal to the FEM backend.
#include <vector>

#include "foliate/fem/detail/tet_mesh.hpp"

namespace foliate::detail {

struct TetRepairOptions {
  /// Rounds of interior relocation; each round after the first adds one ring of interior vertices around the
  /// tets still inverted.
  int rounds = 6;
  /// A relocated vertex aims at a height above each opposite face of at least this fraction of the face's
  /// sqrt(area) (a regular tet has 1.24): room for the next moves, not just a positive volume.
  double margin = 0.1;
  /// Smallest volume of a relocated vertex's tets, relative to a regular tet of the same rms edge length, for
  /// the repair to count as one.
  double min_quality = 1e-3;
};

struct TetRepairResult {
  bool repaired = false;   ///< no tet is inverted, and no relocated vertex's tet is flatter than min_quality
  int inverted = 0;        ///< tets inverted by the move
  int inverted_boundary = 0;  ///< of those, tets whose four vertices are all on the boundary
  int peeled = 0;          ///< boundary tets removed (for two boundary faces: an edge flip of the boundary)
  int relocated = 0;       ///< interior vertices moved
  bool connectivity_changed = false;  ///< tets (and possibly unused boundary vertices) were removed
};

/// Repairs `mesh`, whose vertices are at their moved positions, in place; `fixed[v]` marks the boundary vertices,
/// which stay where they are (on the new surface). A tet with non-positive volume whose four vertices are fixed
/// is removed when at least two of its faces are on the boundary and the removal keeps every boundary edge in
/// two boundary faces; all four on the boundary, the boundary then still interpolates the surface at the same
/// vertices. Any other inverted tet has an interior vertex: those vertices are moved by cyclic projections onto
/// the half-spaces where their tets have positive height (the star's kernel), a move kept only when it raises
/// the star's smallest relative height. Vertices left in no tet are dropped (`mesh.vertices` is compacted and
/// `fixed` with it). Returns with `repaired` false, `mesh` then partly changed, when tets stay inverted.
TetRepairResult repair_inverted_tets(TetMesh& mesh, std::vector<char>& fixed, const TetRepairOptions& options = {});

}  // namespace foliate::detail
