#pragma once
// Isotropic surface remeshing (CGAL Polygon_mesh_processing::isotropic_remeshing), used by the FEM backend
// (paper, Section 2.7: the evolved surface is remeshed once in a few iterations) and by leaf extraction.
#include <cstddef>

#include "foliate/core/progress.hpp"
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

struct RemeshOptions {
  /// Target edge length, absolute (in the mesh's own units); must be > 0.
  double target_edge_length = 0.0;
  /// Split / collapse / flip / relax rounds of CGAL's remesher.
  int iterations = 3;
  /// Keep the feature edges (see feature_angle_deg) as they are: never split or collapse them.
  bool protect_constraints = false;
  /// Edges whose dihedral angle exceeds this (degrees) are feature edges: they stay on the result (vertices
  /// slide along them only). 0 detects none.
  double feature_angle_deg = 0.0;
  /// Lift the result off the input's flat faces onto the smooth surface through its vertices (phong_point,
  /// measures.hpp). Flat, the result is inscribed in the input's polygon and loses the chords' sagitta on
  /// convex parts at every remeshing of a moving surface; lifted, a sphere's vertices stay on it to third
  /// order in the edge length. Not with feature_angle_deg, whose edges it would round.
  bool smooth = false;
  /// Refuse target lengths that would make more faces than this (the remesher's cost is linear in it, and
  /// a target orders of magnitude below the mesh's scale is almost always a unit mistake).
  std::size_t max_faces = 5'000'000;
  /// Polled every few thousand point reads of the remesher (nullptr: never), so that a remeshing of seconds
  /// answers a signal within one.
  Interrupter* interrupter = nullptr;
};

/// Remeshes a closed, manifold, finite triangle mesh to near-equilateral triangles of the target edge length.
/// The result is closed and keeps the orientation. Throws UsageError for bad options (including a target that
/// would exceed max_faces), InvalidInput for a mesh that is open, non-manifold or non-finite, and SolverError
/// when the remesher returns an open or non-finite mesh; Interrupted when the interrupter asks to stop.
SurfaceMesh isotropic_remesh(const SurfaceMesh& mesh, const RemeshOptions& options);

}  // namespace foliate
