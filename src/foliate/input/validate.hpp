#pragma once
// Checks that a mesh bounds a solid the foliation can work on, and applies the repairs that are safe.
// The flow needs a closed, manifold, outward-oriented surface without self-intersections (Mesh_3 and the
// level-set conversion both fail on anything else: method notes, section 6). docs/input.md lists every check.
#include <string>
#include <vector>

#include "foliate/core/progress.hpp"
#include "foliate/core/stats.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

struct ValidationOptions {
  /// Exact test of every face pair for intersection (CGAL; 0.11 s for armadillo's 52k faces here). Switch it
  /// off only for inputs known to be clean: a self-intersecting input makes the tet mesher loop or crash.
  bool check_self_intersections = true;
  /// Accept several closed shells (e.g. a solid with cavities). Each shell is oriented by its nesting
  /// depth (outer boundaries outward, cavity walls inward).
  bool allow_multiple_components = false;
  /// Move the vertices of flaps folded into the solid (no inward offset direction: mesh/measures.hpp's
  /// offset_directions) to the centroid of their neighbours, none further than its longest edge, unless
  /// that makes faces intersect or changes the volume (below). Without it the first leaves cross the input
  /// at such a flap (docs/input.md, step 10).
  bool flatten_folds = true;
  /// The flattening is undone when it changes the enclosed volume by more than this fraction: the vertices
  /// were then a sharp feature (a knife edge), not a thin flap (hand.off's repair changes it by 6e-5).
  double flatten_folds_volume_change = 1e-3;
  /// A face with area below degenerate_area_ratio * bbox_diagonal^2 counts as degenerate.
  double degenerate_area_ratio = 1e-12;
  /// Polled in the self-intersection test, the one check that takes seconds on inputs of millions of faces
  /// (nullptr: never); Interrupted when it asks to stop.
  Interrupter* interrupter = nullptr;
};

/// What validate_or_repair (input/mesh_repair.hpp) changed; `method` is empty when the mesh was not repaired.
struct RepairSummary {
  /// The steps in order: "fill_holes", "autorefine", "largest_component" (the local repairs); or "alpha_wrap",
  /// after "fill_holes" when the wrap took the filled mesh, and before "largest_component" when it kept one part.
  std::vector<std::string> method;
  std::string defect;  ///< validation's message for the input as given
  /// Symmetric Hausdorff distance (sampled, metrics/distance.hpp) between the repaired mesh and the input,
  /// relative to the input's bounding-box diagonal.
  double hausdorff = 0;
  int vertices_before = 0, faces_before = 0;  ///< the input as given
  int vertices_after = 0, faces_after = 0;    ///< the repaired mesh, after validation's own repairs
  long boundary_edges_before = 0;
  int holes_filled = 0;
  long intersecting_pairs_before = 0;  ///< after the holes are filled (0 when a hole is too large to fill)
  /// Edge-connected, after filling and autorefinement, or of the wrap (0 when a hole is too large to fill and
  /// no wrap ran).
  int components_before = 0;
  int components_dropped = 0;
  double volume_before = 0;   ///< enclosed by the input as given (holes make it approximate), absolute
  double volume_after = 0;
  double alpha = 0, offset = 0;  ///< the wrap's, absolute; 0 without a wrap
  std::string local_failure;  ///< why the local repairs were not enough, when the wrap ran
  double seconds = 0;         ///< the repair and its validation, without the first (failed) validation
};

struct ValidationReport {
  std::vector<std::string> repairs;   ///< each repair applied, e.g. "removed 2 vertices no face uses"
  std::vector<std::string> warnings;  ///< defects left in place that the foliation tolerates
  int vertices = 0;                   ///< after the repairs
  int faces = 0;
  int components = 0;
  int genus = 0;
  double volume = 0;  ///< enclosed volume, positive
  double area = 0;
  BoundingBox bbox;
  int unused_vertices_removed = 0;
  int duplicate_vertices_merged = 0;
  int duplicate_faces_removed = 0;
  int degenerate_faces_removed =
      0;  ///< faces with a repeated vertex, and near-zero-area faces collapsed or flipped away
  int degenerate_faces_remaining = 0;  ///< near-zero-area faces that could not be removed safely (a warning)
  int faces_reoriented = 0;            ///< faces flipped to agree with their neighbours and to point outward
  /// Edges where the surface turns back on itself: the unit normals of the two faces have a dot product below
  /// -0.9 (an interior angle under 26 degrees: a turned-over sliver or a knife edge). Tolerated with a
  /// warning: there no small inward offset of the mesh stays inside it, so the first leaves may cross it.
  int folded_edges = 0;
  int fold_vertices_moved = 0;      ///< by flatten_folds
  /// Vertices without an inward offset direction that flatten_folds left in place (a warning; 0 when it is off).
  int fold_vertices_remaining = 0;
  bool self_intersections_checked = false;
  RepairSummary repair;  ///< with --repair
  Stats stats;  ///< seconds per check ("validate.topology", "validate.self_intersections")
};

/// Checks and (where safe) repairs `mesh` in place, in this order: empty, out-of-range indices, non-finite
/// coordinates, faces with a repeated vertex (dropped), duplicate faces (dropped), unused vertices (removed),
/// coordinate scale, vertices at the same position (merged unless that makes the mesh non-manifold),
/// boundary edges, non-manifold edges and vertices, orientation (made consistent by BFS over faces, then
/// outward), connected components, near-zero-area faces (collapsed or flipped when the mesh stays closed
/// and manifold), flaps folded into the solid (flattened), folded edges (a warning), zero volume,
/// self-intersections. Throws InvalidInput with a one-line message naming the defect, its count and an
/// example location when the mesh cannot be foliated.
/// `uv` (optional, as read by read_mesh) is kept in step: its per-face table is dropped, flipped and
/// rebuilt with the faces, so it still matches the mesh after the repairs (UsageError if its face count
/// differs from the mesh's on entry).
ValidationReport validate(SurfaceMesh& mesh, const ValidationOptions& options = {},
                          TextureCoords* uv = nullptr);

}  // namespace foliate
