#pragma once
// Tetrahedral mesh of the inverted domain (paper, Section 2.4) and its CGAL Mesh_3 generator.
// Internal to the FEM backend.
#include <array>
#include <vector>

#include "foliate/core/progress.hpp"
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {
struct FemOptions;
}

namespace foliate::detail {

struct TetMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 4>> tets;  ///< positively oriented (det[p1-p0, p2-p0, p3-p0] > 0)
};

/// Sizing of the surface facets of the tet mesh. Lengths are local: at a point x of the inverted domain the
/// unit is `edge_scale * |x|^2`, the length that a normalized-space edge of length `edge_scale` has after
/// inversion (I scales lengths by 1/|x_normalized|^2 = |x|^2). So the tets follow the surface mesh's own
/// resolution, which the backend keeps uniform in normalized space.
struct TetMeshingParams {
  double edge_scale = 0.0;      ///< normalized-space edge length of the surface mesh
  double facet_size = 1.0;      ///< Mesh_3 facet_size (Delaunay ball radius), in local units
  double facet_distance = 0.1;  ///< Mesh_3 facet_distance, in local units
  double facet_angle = 25.0;    ///< degrees
  double cell_radius_edge_ratio = 3.0;
  double cell_size = 0.0;       ///< Mesh_3 cell_size, in local units; 0 bounds the cells by shape only
  double min_radius = 1.0;      ///< |x| below which the local unit stops shrinking (the source side)
  unsigned seed = 0;            ///< Mesh_3's random generator
  std::size_t max_vertices = 0; ///< Mesh_3 stops at this many vertices (SolverError); 0: no cap
};

/// The parameters the FEM backend meshes its free surface `surface` with: the options' Mesh_3 criteria in units
/// of `edge_scale` (the surface's normalized edge length), sizes inside stopping at the closest surface point.
TetMeshingParams tet_meshing_params(const FemOptions& options, const SurfaceMesh& surface, double edge_scale);

/// Tetrahedralizes the domain bounded by `boundary` (closed, outward-oriented, manifold) with CGAL Mesh_3
/// (no perturbation, no exudation). Only the cells inside the domain are kept; unused vertices are dropped.
/// Throws SolverError when the mesher yields no cells or reaches max_vertices, Interrupted when `interrupter`
/// asks to stop (polled from a watcher thread every 50 ms while Mesh_3 runs).
TetMesh generate_tet_mesh(const SurfaceMesh& boundary, const TetMeshingParams& params, Interrupter& interrupter);

}  // namespace foliate::detail
