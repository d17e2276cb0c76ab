#pragma once
// The paper's FEM backend (Sections 2.4 to 2.8, 3.2, 3.3): CGAL Mesh_3 tets of the inverted domain, P1 FEM
// for the harmonic part g of the potential Phi = Q G + g, least-squares transfer of grad g to the free
// surface mesh, regularized normal evolution, periodic surface remeshing, and tet reuse between
// regenerations. docs/fem.md describes every option and the discretization.
#include <cstddef>
#include <memory>
#include <type_traits>

#include "foliate/fem/surgery.hpp"
#include "foliate/flow/backend.hpp"
#include "foliate/flow/option_table.hpp"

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
  /// the plain vertex-wise inverted input. Remeshing keeps the input's face count either way. Without it
  /// dino.off from a point inside its body folds at step 1, and the volume error and moment drift are
  /// higher (docs/fem.md, "Initial surface").
  double refine_input = 0.1;
  /// Eq. 16 / Section 3.3.2: weight of the Laplacian term of the position update, times mu, the smallest
  /// non-zero eigenvalue of the surface's cotangent Laplacian.
  double eps2 = 6e-7;

  /// Remesh the free surface after every this many steps (Section 2.7: "once in a few iterations"; the paper
  /// gives no number). Every step keeps hand.off's and homer.off's fronts free of self-intersections and is
  /// faster than every 5 on every mesh measured but armadillo.off (docs/fem.md, "Remeshing every step").
  /// 0 never remeshes.
  int remesh_every = 1;
  /// Face count the remeshed free surface aims at; 0 keeps the input's face count, or for an input coarser
  /// than a mean normalized edge of 0.15, which is remeshed before the first step (its sharp edges kept),
  /// the count of a mean edge of 0.06 and at least 2000. The remesher works on the surface inverted back to
  /// normalized coordinates, where its resolution is uniform (docs/fem.md).
  int surface_faces = 0;
  /// Rounds of CGAL isotropic remeshing per remesh.
  int remesh_iterations = 3;

  /// Regenerate the tet mesh with Mesh_3 every this many steps (Section 3.2: 20); between regenerations the
  /// tets follow the surface by harmonic extension (Section 2.8). A move that would invert a tet triggers an
  /// early regeneration.
  int regenerate_every = 20;
  /// Where moving the tets inverts some (Section 2.8), repair them locally (remove inverted tets lying on the
  /// boundary, relocate interior vertices; fem/detail/tet_repair.hpp) and regenerate only when that fails.
  bool tet_repair = true;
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

/// The FEM options' table (flow/option_table.hpp): key, flag, help and allowed range of each.
template <class O, class V>
std::enable_if_t<std::is_same_v<std::remove_const_t<O>, FemOptions>> visit_options(O& o, V&& v) {
  using R = OptionRange;
  v(OptionSpec{"eps1", "--fem-eps1", "Smoothness weight of the velocity transfer (Eq. 15)", R::positive()}, o.eps1);
  v(OptionSpec{"eps2", "--fem-eps2", "Laplacian weight of the position update, times mu (Eq. 16)", R::at_least(0)},
    o.eps2);
  v(OptionSpec{"remesh_every", "--fem-remesh-every", "Remesh the free surface every N steps (0: never)",
               R::at_least(0)},
    o.remesh_every);
  v(OptionSpec{"surface_faces", "--fem-surface-faces",
               "Face count of the remeshed free surface (0: the input's; a coarse input's at least 2000)",
               R::at_least(0)},
    o.surface_faces);
  v(OptionSpec{"remesh_iterations", "--fem-remesh-iterations", "Isotropic remeshing rounds per remesh",
               R::at_least(1)},
    o.remesh_iterations);
  v(OptionSpec{"regenerate_every", "--fem-regenerate-every", "Regenerate the tets every N steps (Section 3.2)",
               R::at_least(1)},
    o.regenerate_every);
  v(OptionSpec{"tet_repair", "--fem-tet-repair",
               "Repair the tets a move inverts (remove boundary ones, relocate interior vertices) before regenerating "
               "(1) or always regenerate (0)"},
    o.tet_repair);
  v(OptionSpec{"tet_facet_size", "--fem-facet-size", "Mesh_3 facet size, relative to the local inverted edge length",
               R::positive()},
    o.tet_facet_size);
  v(OptionSpec{"tet_facet_distance", "--fem-facet-distance",
               "Mesh_3 facet distance, relative to the local inverted edge length", R::positive()},
    o.tet_facet_distance);
  v(OptionSpec{"tet_facet_angle", "--fem-facet-angle", "Mesh_3 facet angle bound, degrees", R{0, 30, true, false},
               "(Mesh_3 terminates only up to 30)"},
    o.tet_facet_angle);
  v(OptionSpec{"tet_cell_radius_edge_ratio", "--fem-radius-edge", "Mesh_3 cell radius-edge ratio bound",
               R::at_least(2)},
    o.tet_cell_radius_edge_ratio);
  v(OptionSpec{"tet_cell_size", "--fem-cell-size",
               "Mesh_3 cell size bound, relative to the local inverted edge length (0: cells bounded by shape only)",
               R::at_least(0)},
    o.tet_cell_size);
  v(OptionSpec{"mesh_seed", "--fem-seed", "Seed of Mesh_3's random generator"}, o.mesh_seed);
  v(OptionSpec{"tet_max_vertices", "--fem-max-tet-vertices",
               "Mesh_3 stops with a solver error at this many vertices (bounded memory)", R::at_least(1000)},
    o.tet_max_vertices);
  v(OptionSpec{"use_cholmod", "--fem-cholmod", "Factor with CHOLMOD supernodal (1) or Eigen SimplicialLDLT (0)"},
    o.use_cholmod);
  v(OptionSpec{"evolution_substeps", "--fem-substeps", "Runge-Kutta sub-steps per step of the surface motion",
               R::at_least(1)},
    o.evolution_substeps);
  v(OptionSpec{"corrector", "--fem-corrector", "Heun corrector: a second FEM solve per step (1) or not (0)"},
    o.corrector);
  v(OptionSpec{"max_move", "--fem-max-move",
               "Largest move of a vertex per FEM update, in its edge lengths; steps are split into sub-steps to keep it",
               R::positive()},
    o.max_move);
  v(OptionSpec{"max_substeps", "--fem-max-substeps",
               "Cap on the sub-steps of one step (past it the fastest vertices move more than --fem-max-move)",
               R::at_least(1)},
    o.max_substeps);
  v(OptionSpec{"refine_input", "--fem-refine-input",
               "Refine the inverted input towards its exact image to this fraction of its mean edge before the first "
               "step (0: off, the plain vertex-wise inverted input)",
               R::at_least(0)},
    o.refine_input);
  v(OptionSpec{"transfer_lumped", "--fem-transfer-lumped",
               "Lumped Eq. 15: vertex values are convex combinations of the samples (1) or the plain least squares (0)"},
    o.transfer_lumped);
  v(OptionSpec{"thin_relax", "--fem-thin-relax",
               "Relax surface parts thinner than this many edge lengths (threads, folds) after every update (0: off)",
               R::at_least(0)},
    o.thin_relax);
  v(OptionSpec{"thin_relax_iterations", "--fem-thin-relax-iterations", "Smoothing rounds of that relaxation per update",
               R::at_least(1)},
    o.thin_relax_iterations);
  v(OptionSpec{"surgery_criterion", "--fem-surgery",
               "Surgery past flow singularities while the genus is above 0 (Section 2.9): degenerate faces by sdf "
               "(shape diameter), area, or off"},
    o.surgery.criterion,
    OptionChoices<SurgeryCriterion>{
        {"off", SurgeryCriterion::Off}, {"area", SurgeryCriterion::Area}, {"sdf", SurgeryCriterion::Sdf}});
  v(OptionSpec{"surgery_theta", "--fem-surgery-theta",
               "Area criterion: degenerate below this fraction of the leaf's total area (paper: 1e-7 to 1e-5)",
               R::open(0, 1)},
    o.surgery.theta);
  v(OptionSpec{"surgery_mu", "--fem-surgery-mu",
               "SDF criterion: degenerate below this fraction of the leaf's bounding-box diagonal (paper: 5e-3 to 2e-2)",
               R::open(0, 1)},
    o.surgery.mu);
  v(OptionSpec{"surgery_t1", "--fem-surgery-t1",
               "Surgery acts only on more than t1 degenerate faces (the least removed at once)", R::at_least(0)},
    o.surgery.t1);
  v(OptionSpec{"surgery_t2", "--fem-surgery-t2",
               "More than t2 degenerate faces are removed at once (the most left unhandled; above t1)", R::at_least(1)},
    o.surgery.t2);
  v(OptionSpec{"surgery_patience", "--fem-surgery-patience",
               "End the run with a solver error after this many steps in a row with more than t2 degenerate faces "
               "whose removal would not lower the genus",
               R::at_least(1)},
    o.surgery.patience);
  v(OptionSpec{"surgery_contact", "--fem-surgery-contact",
               "Cut a handle where a sub-step would make the free surface pass through itself (1), or only by the "
               "degenerate-face rule once per step (0)"},
    o.surgery.contact);
  v(OptionSpec{"surgery_sdf_rays", "--fem-surgery-sdf-rays", "Rays per face of the shape diameter function",
               R::at_least(1)},
    o.surgery.sdf_rays);
  v(OptionSpec{"surgery_sdf_cone_angle", "--fem-surgery-sdf-cone", "Opening angle of the SDF's ray cone, radians",
               R::open(0, 3.14159265358979323846)},
    o.surgery.sdf_cone_angle);
}

/// The FEM backend. Throws UsageError for invalid options.
std::unique_ptr<FlowBackend> make_fem_backend(const FemOptions& options = {});

}  // namespace foliate
