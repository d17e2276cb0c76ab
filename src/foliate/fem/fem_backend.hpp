#pragma once
// The paper's FEM backend (Sections 2.4 to 2.8, 3.2, 3.3): CGAL Mesh_3 tets of the inverted domain, P1 FEM
// for the harmonic part g of the potential Phi = Q G + g, least-squares transfer of grad g to the free
// surface mesh, regularized normal evolution, periodic surface remeshing, and tet reuse between
// regenerations. docs/fem.md describes every option and the discretization.
#include <cstddef>
#include <memory>

#include "foliate/fem/surgery.hpp"
#include "foliate/flow/backend.hpp"

namespace foliate {

struct FemOptions {
  /// Eq. 15 / Section 3.3.1: weight of the smoothness term in the transfer of grad g from the tet boundary to
  /// the surface mesh. The term is the area-weighted Dirichlet energy (dimensionless, see docs/fem.md).
  double eps1 = 0.09;
  /// Eq. 15 with the sample mass lumped (diag(B^T 1) for B^T B, negative cotangent weights dropped): every
  /// vertex value is then a convex combination of the tet-boundary samples, so the transfer cannot overshoot
  /// (hand.off: 43 of 1197 vertices got u_n < 0 from 4 negative samples without it, 4 with it; docs/fem.md).
  bool transfer_lumped = true;
  /// Refine the inverted input towards its exact image (refine_inverted) until no edge midpoint departs from
  /// it by more than this fraction of the mean inverted edge length, before the first tet meshing; 0 uses
  /// the plain vertex-wise inverted input. Remeshing keeps the input's face count either way. The default
  /// since the seventh session: without it dino.off from a point inside its body folds at step 1, and the
  /// volume error and moment drift are lower with it (docs/fem.md, "Initial surface").
  double refine_input = 0.1;
  /// Eq. 16 / Section 3.3.2: weight of the Laplacian term of the position update, times mu, the smallest
  /// non-zero eigenvalue of the surface's cotangent Laplacian.
  double eps2 = 6e-7;

  /// Remesh the free surface after every this many steps (Section 2.7: "once in a few iterations"; the paper
  /// gives no number). Every step keeps hand.off's and homer.off's fronts free of self-intersections and is
  /// faster than every 5 on every mesh measured but armadillo.off (docs/fem.md, "Remeshing every step").
  /// 0 never remeshes.
  int remesh_every = 1;
  /// Face count the remeshed free surface aims at; 0 keeps the input's face count. The remesher works on the
  /// surface inverted back to normalized coordinates, where its resolution is uniform (docs/fem.md).
  int surface_faces = 0;
  /// Rounds of CGAL isotropic remeshing per remesh.
  int remesh_iterations = 3;

  /// Regenerate the tet mesh with Mesh_3 every this many steps (Section 3.2: 20); between regenerations the
  /// tets follow the surface by harmonic extension (Section 2.8). A move that would invert a tet triggers an
  /// early regeneration.
  int regenerate_every = 20;
  /// Mesh_3 facet_size, relative to the surface's local edge length (normalized-space edge length of the
  /// surface mesh times |x|^2, the length an edge has after inversion).
  double tet_facet_size = 1.0;
  /// Mesh_3 facet_distance, relative to the same local edge length.
  double tet_facet_distance = 0.1;
  /// Mesh_3 facet_angle, degrees.
  double tet_facet_angle = 25.0;
  /// Mesh_3 cell_radius_edge_ratio.
  double tet_cell_radius_edge_ratio = 3.0;
  /// Mesh_3 cell_size, relative to the local edge length (with |x| clamped below at the closest surface
  /// point's distance); 0 bounds the cells by shape only (graded from the surface, fewest tets).
  double tet_cell_size = 0.0;
  /// Seed of Mesh_3's random generator: fixed, so that runs are reproducible.
  unsigned mesh_seed = 0;
  /// Mesh_3 stops with a SolverError at this many vertices: bounded memory (about 1 GB) when a surface has
  /// features far finer than its edges.
  std::size_t tet_max_vertices = 2000000;

  /// Factor the tet stiffness matrix with CHOLMOD's supernodal LLT (true) or Eigen's SimplicialLDLT.
  bool use_cholmod = true;
  /// Runge-Kutta 4 sub-steps per step for moving the surface vertices; the analytic part Q grad G is
  /// re-evaluated at every stage, grad g is interpolated between predictor and corrector.
  int evolution_substeps = 4;
  /// Heun predictor-corrector on grad g: a second FEM solve on the predicted surface per step, making the
  /// time integration second order (the enclosed volume then grows by |Q| dtau to well under 1%).
  bool corrector = true;
  /// Largest normal move of a surface vertex in one explicit update, in units of its mean incident edge length;
  /// a driver step is split into equal sub-steps (each a full FEM solve) to respect it. The paper takes one
  /// update per step; on inputs with thin features near the source that update moves tips by several edge
  /// lengths and goes unstable (docs/fem.md, "Sub-steps").
  double max_move = 1.0;
  /// Cap on the sub-steps of one driver step: a single vertex with a tiny edge must not stall the run; past
  /// the cap, the fastest vertices move more than max_move.
  int max_substeps = 16;
  /// Thin parts: after every update, vertices whose normal segment, this many of their mean edge lengths to each
  /// side, meets a non-incident face of the surface (threads left by collapsed fingers, folds) are
  /// relaxed with their 1-ring towards their neighbours' mean, never against the outward normal. 0 turns it off.
  double thin_relax = 1.0;
  /// Jacobi rounds of that relaxation per update.
  int thin_relax_iterations = 5;

  /// Section 2.9: surgery past flow singularities while the free surface has genus > 0 (degenerate faces by
  /// area or SDF, the t1/t2 rule, removal when the genus drops, hole filling); fem/surgery.hpp, docs/fem.md.
  SurgeryOptions surgery;
};

/// The FEM backend. Throws UsageError for invalid options.
std::unique_ptr<FlowBackend> make_fem_backend(const FemOptions& options = {});

}  // namespace foliate
