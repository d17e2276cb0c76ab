#include "backend_flags.hpp"

namespace foliate::cli {

void add_flow_flags(CLI::App& cmd, FoliationOptions& o) {
  cmd.add_option("--dtau", o.flow.dtau, "Time step of the flow (paper, Section 3.1)")->capture_default_str();
  cmd.add_option("--alpha", o.flow.alpha,
                 "Requested move per step of the free surface point closest to the source, as a fraction of its distance (Section 3.1)")
      ->capture_default_str();
  cmd.add_option("--sphericity", o.flow.sphericity_tolerance,
                 "Stop when the free surface's (r_max - r_min) / r_mean about the source is at most this")
      ->capture_default_str();
  cmd.add_option("--max-steps", o.flow.max_steps, "Stop after this many steps (reported as not converged)")
      ->capture_default_str();
  cmd.add_option("--time-budget", o.flow.time_budget_s, "Stop the flow after this many seconds (0: no limit)")
      ->capture_default_str();
  cmd.add_option("--margin", o.frame.margin,
                 "Normalization scale = margin * max distance from the injection point to the input (> 1)")
      ->capture_default_str();
  cmd.add_flag("--no-self-intersection-check", [&o](std::int64_t) { o.validation.check_self_intersections = false; },
               "Skip the self-intersection test of the input (a self-intersecting input then runs at your risk)");
  cmd.add_flag("--no-flatten-folds", [&o](std::int64_t) { o.validation.flatten_folds = false; },
               "Keep the input's flaps folded into the solid as given (the first leaves may then cross it there)");
}

}  // namespace foliate::cli

namespace foliate::cli {

void add_backend_flags(CLI::App& cmd, FoliationOptions& o) {
  FemOptions& f = o.fem;
  const char* fem = "FEM backend (docs/fem.md)";
  cmd.add_option("--fem-eps1", f.eps1, "Smoothness weight of the velocity transfer (Eq. 15)")->capture_default_str()->group(fem);
  cmd.add_option("--fem-eps2", f.eps2, "Laplacian weight of the position update, times mu (Eq. 16)")->capture_default_str()->group(fem);
  cmd.add_option("--fem-remesh-every", f.remesh_every, "Remesh the free surface every N steps (0: never)")->capture_default_str()->group(fem);
  cmd.add_option("--fem-surface-faces", f.surface_faces, "Face count of the remeshed free surface (0: the input's)")->capture_default_str()->group(fem);
  cmd.add_option("--fem-remesh-iterations", f.remesh_iterations, "Isotropic remeshing rounds per remesh")->capture_default_str()->group(fem);
  cmd.add_option("--fem-regenerate-every", f.regenerate_every, "Regenerate the tets every N steps (Section 3.2)")->capture_default_str()->group(fem);
  cmd.add_option("--fem-facet-size", f.tet_facet_size, "Mesh_3 facet size, relative to the local inverted edge length")->capture_default_str()->group(fem);
  cmd.add_option("--fem-facet-distance", f.tet_facet_distance, "Mesh_3 facet distance, relative to the local inverted edge length")->capture_default_str()->group(fem);
  cmd.add_option("--fem-facet-angle", f.tet_facet_angle, "Mesh_3 facet angle bound, degrees")->capture_default_str()->group(fem);
  cmd.add_option("--fem-radius-edge", f.tet_cell_radius_edge_ratio, "Mesh_3 cell radius-edge ratio bound")->capture_default_str()->group(fem);
  cmd.add_option("--fem-cell-size", f.tet_cell_size, "Mesh_3 cell size bound, relative to the local inverted edge length (0: cells bounded by shape only)")->capture_default_str()->group(fem);
  cmd.add_option("--fem-seed", f.mesh_seed, "Seed of Mesh_3's random generator")->capture_default_str()->group(fem);
  cmd.add_option("--fem-max-tet-vertices", f.tet_max_vertices, "Mesh_3 stops with a solver error at this many vertices (bounded memory)")->capture_default_str()->group(fem);
  cmd.add_option("--fem-cholmod", f.use_cholmod, "Factor with CHOLMOD supernodal (1) or Eigen SimplicialLDLT (0)")->capture_default_str()->group(fem);
  cmd.add_option("--fem-substeps", f.evolution_substeps, "Runge-Kutta sub-steps per step of the surface motion")->capture_default_str()->group(fem);
  cmd.add_option("--fem-corrector", f.corrector, "Heun corrector: a second FEM solve per step (1) or not (0)")->capture_default_str()->group(fem);
  cmd.add_option("--fem-max-move", f.max_move, "Largest move of a vertex per FEM update, in its edge lengths; steps are split into sub-steps to keep it")->capture_default_str()->group(fem);
  cmd.add_option("--fem-max-substeps", f.max_substeps, "Cap on the sub-steps of one step (past it the fastest vertices move more than --fem-max-move)")->capture_default_str()->group(fem);
  cmd.add_option("--fem-refine-input", f.refine_input, "Refine the inverted input towards its exact image to this fraction of its mean edge before the first step (0: off, the plain vertex-wise inverted input; without it dino.off folds at step 1 from points inside its body)")->capture_default_str()->group(fem);
  cmd.add_option("--fem-transfer-lumped", f.transfer_lumped, "Lumped Eq. 15: vertex values are convex combinations of the samples (1) or the plain least squares (0)")->capture_default_str()->group(fem);
  cmd.add_option("--fem-thin-relax", f.thin_relax, "Relax surface parts thinner than this many edge lengths (threads, folds) after every update (0: off)")->capture_default_str()->group(fem);
  cmd.add_option("--fem-thin-relax-iterations", f.thin_relax_iterations, "Smoothing rounds of that relaxation per update")->capture_default_str()->group(fem);
  cmd.add_option("--fem-surgery", f.surgery.criterion, "Surgery past flow singularities while the genus is above 0 (Section 2.9): degenerate faces by sdf (shape diameter), area, or off")
      ->transform(CLI::CheckedTransformer(std::map<std::string, SurgeryCriterion>{
          {"off", SurgeryCriterion::Off}, {"area", SurgeryCriterion::Area}, {"sdf", SurgeryCriterion::Sdf}}))
      ->default_str(to_string(f.surgery.criterion))
      ->group(fem);
  cmd.add_option("--fem-surgery-theta", f.surgery.theta, "Area criterion: degenerate below this fraction of the leaf's total area (paper: 1e-7 to 1e-5)")->capture_default_str()->group(fem);
  cmd.add_option("--fem-surgery-mu", f.surgery.mu, "SDF criterion: degenerate below this fraction of the leaf's bounding-box diagonal (paper: 5e-3 to 2e-2)")->capture_default_str()->group(fem);
  cmd.add_option("--fem-surgery-t1", f.surgery.t1, "Surgery acts only on more than t1 degenerate faces (the least removed at once)")->capture_default_str()->group(fem);
  cmd.add_option("--fem-surgery-t2", f.surgery.t2, "More than t2 degenerate faces are removed at once (the most left unhandled)")->capture_default_str()->group(fem);
  cmd.add_option("--fem-surgery-patience", f.surgery.patience, "End the run with a solver error after this many steps in a row with more than t2 degenerate faces whose removal would not lower the genus")->capture_default_str()->group(fem);
  cmd.add_option("--fem-surgery-sdf-rays", f.surgery.sdf_rays, "Rays per face of the shape diameter function")->capture_default_str()->group(fem);
  cmd.add_option("--fem-surgery-sdf-cone", f.surgery.sdf_cone_angle, "Opening angle of the SDF's ray cone, radians")->capture_default_str()->group(fem);

  LevelSetOptions& l = o.levelset;
  const char* ls = "Level-set backend (docs/levelset.md)";
  cmd.add_option("--ls-resolution", l.resolution, "Voxels across the inverted domain's largest extent")->capture_default_str()->group(ls);
  cmd.add_option("--ls-coarsen-to", l.coarsen_to, "Fraction of the resolution the domain spans after a coarsening")->capture_default_str()->group(ls);
  cmd.add_option("--ls-band", l.band_half_width, "Narrow-band half width in voxels")->capture_default_str()->group(ls);
  cmd.add_option("--ls-time-order", l.time_order, "1: forward Euler, 2: Heun (two potential solves per step)")->capture_default_str()->group(ls);
  cmd.add_option("--ls-scheme", l.scheme, "Upwind scheme of the advection: first (Godunov) or weno5 (HJ-WENO5)")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, AdvectionScheme>{{"first", AdvectionScheme::FirstOrder}, {"weno5", AdvectionScheme::Weno5}}))
      ->default_str("weno5")
      ->group(ls);
  cmd.add_option("--ls-tolerance", l.solver_tolerance, "Relative residual of the potential solve")->capture_default_str()->group(ls);
  cmd.add_option("--ls-max-iterations", l.solver_max_iterations, "Iteration cap of one potential solve")->capture_default_str()->group(ls);
  cmd.add_option("--ls-max-front-move", l.max_front_move, "Largest front move per velocity evaluation, in voxels; steps are split into sub-steps to keep it")->capture_default_str()->group(ls);
  cmd.add_option("--ls-theta-min", l.theta_min, "Lower bound of the interface fraction in the Dirichlet stencil")->capture_default_str()->group(ls);
  cmd.add_option("--ls-min-front-move", l.min_front_move, "Smallest front move per sub-step, in voxels (keeps consecutive fronts strictly ordered)")->capture_default_str()->group(ls);
  cmd.add_option("--ls-leaf-separation", l.leaf_separation, "Smallest gap between consecutive fronts per step, in units of h^2/R (keeps vertex-wise inverted leaves from crossing; 0 turns it off)")->capture_default_str()->group(ls);
  cmd.add_option("--ls-input-containment", l.input_containment, "After the first step the front encloses the input's image, except where the input lies farther outside it than this many voxels (a feature the grid lost); 0 turns it off")->capture_default_str()->group(ls);
  cmd.add_option("--ls-extraction", l.extraction, "Free-surface extraction: tets (marching tetrahedra: fronts ordered on one grid give leaves that do not cross) or vdb (volumeToMesh, about a third of the triangles)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, SurfaceExtraction>{
          {"tets", SurfaceExtraction::MarchingTetrahedra}, {"vdb", SurfaceExtraction::VolumeToMesh}}))
      ->default_str("tets")
      ->group(ls);
  cmd.add_option("--ls-adaptivity", l.mesh_adaptivity, "volumeToMesh adaptivity in [0, 1] (--ls-extraction vdb)")->capture_default_str()->group(ls);
}

}  // namespace foliate::cli
