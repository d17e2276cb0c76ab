#pragma once
// The narrow-band level-set backend (method notes, section 5): the inverted domain as an OpenVDB signed
// distance grid; Phi = Q G + g with g harmonic, solved on the interior voxels (multigrid-preconditioned CG,
// levelset/potential_solver.hpp); the normal speed u_n = -dPhi/dn at the interface, extended into the band
// from each voxel's closest interface point; upwind advection phi_t + u_n |grad phi| = 0 with CFL sub-steps; renormalization;
// coarsening as the domain grows; the free surface by marching tetrahedra (or volumeToMesh). Topology
// changes need no surgery.
// docs/levelset.md describes the discretization and the measured cost of each option.
#include <memory>
#include <string>
#include <type_traits>

#include "foliate/flow/backend.hpp"
#include "foliate/flow/option_table.hpp"

namespace foliate {

/// Upwind spatial scheme of the advection (OpenVDB's biased gradient schemes). OpenVDB 10.0.1's
/// THIRD_BIAS is left out on purpose: measured here, a sphere advected at unit normal speed with it comes
/// out 3 to 6 % out of round after one driver step, against 0.1 % with HJWENO5 (docs/levelset.md).
enum class AdvectionScheme {
  FirstOrder = 1,  ///< first-order Godunov upwind (math::FIRST_BIAS)
  Weno5 = 5,       ///< fifth-order Hamilton-Jacobi WENO (math::HJWENO5_BIAS)
};

/// How the free surface is extracted from the grid each step.
enum class SurfaceExtraction {
  /// The exact zero set of the grid's piecewise-linear interpolant on the Kuhn tetrahedra
  /// (levelset/marching_tetrahedra.hpp): fronts ordered at every voxel give leaves that cannot cross.
  MarchingTetrahedra = 0,
  /// OpenVDB's volumeToMesh (dual: one vertex per voxel, about a third of the triangles), with mesh_adaptivity.
  VolumeToMesh = 1,
};

struct LevelSetOptions {
  /// Voxels across the input's largest bounding-box extent of the grid in original (normalized)
  /// coordinates on which the flow starts (method notes, section 8): the Kelvin transform of the inverted
  /// potential, solved outside the leaf, moves it with speed |Q| |x|^5 |grad u| / (4 pi). The flow moves to
  /// the inverted grid once that resolves the front as finely. 0 starts on the inverted grid (which loses
  /// features of size s at distance rho from the source below rho^2 times its voxel).
  int original_resolution = 128;
  /// On the original-coordinates grid the potential is solved on a lattice this many voxels coarser than the
  /// front's (every potential_coarsening-th lattice point of the level set), in [1, 3] and at most
  /// band_half_width: the potential is smooth at the scale of the front's voxel, while the front's own
  /// features need the fine lattice. The sub-steps then move the front by max_front_move coarse voxels.
  int potential_coarsening = 2;
  /// Voxels across the largest bounding-box extent of the inverted domain. Sets the voxel size at
  /// initialize(); when the growing domain exceeds it, the grid is coarsened (see coarsen_to). Cost grows
  /// like resolution^3 (the potential solve) and resolution^2 (the band).
  int resolution = 96;
  /// After a coarsening the domain spans coarsen_to * resolution voxels, in (0.5, 1).
  double coarsen_to = 0.8;
  /// Narrow-band half width in voxels, each side of the interface (>= 3 for the upwind stencils).
  double band_half_width = 3.0;
  /// Time integration of each sub-step: 1 = forward Euler with the velocity frozen over it (the paper's
  /// explicit step); 2 = Heun's method (two potential solves and a rebuild per sub-step). With sub-steps
  /// of at most max_front_move voxels, Euler measured the same final sphericity and nesting as Heun on
  /// the default shape at 60 % of the cost (docs/levelset.md).
  int time_order = 1;
  /// Spatial upwind scheme of the advection.
  AdvectionScheme scheme = AdvectionScheme::Weno5;
  /// Relative residual ||b - A g|| / ||b|| at which the potential solve stops.
  double solver_tolerance = 1e-6;
  /// CG iteration cap of one potential solve; reaching it throws SolverError.
  int solver_max_iterations = 300;
  /// Lower bound of the interface fraction theta (in voxels) in the Dirichlet treatment, so that the
  /// diagonal 1/theta stays bounded when the interface passes through a voxel centre.
  double theta_min = 1e-3;
  /// Largest move of the front, in voxels, per velocity evaluation: a driver step is split into equal
  /// sub-steps (each a Heun or Euler update) so that the fastest interface point moves at most this far.
  /// The explicit update amplifies grid-scale bumps when it moves the front several voxels (the bound for
  /// the finest mode is 2/pi voxels; docs/levelset.md); the cost is one or two potential solves per sub-step.
  /// Half a voxel also bounds the Euler step's frozen-velocity error: the sphere's volume law holds to
  /// 0.7 % over 6 steps (1.4 % at one voxel).
  double max_front_move = 0.5;
  /// Smallest outward move of the front per sub-step, in voxels, enforced by the outward clamp so that
  /// consecutive fronts are strictly ordered at every voxel (the exact flow has u_n > 0 everywhere), in
  /// [0, 0.1).
  double min_front_move = 1e-3;
  /// Smallest gap between consecutive fronts per driver step, in units of h^2 / R (h the voxel size, R
  /// the distance from the source in inverted coordinates), in [0, 10]: above 1 the flat triangles of
  /// vertex-wise inverted leaves cannot make disjoint fronts cross (keep_separated()); 0 turns it off.
  double leaf_separation = 2.0;
  /// After the first step the front is made to enclose the exact image of the input with that gap, so
  /// leaf 1 lies inside the input. On the original grid a region of the input more than a voxel outside the
  /// front (a gap the grid filled) is opened whole if it lies within this many voxels, in [0, 2], and left
  /// otherwise; on the inverted grid each sample within this many voxels is contained; 0 turns it off. The
  /// pieces still outside afterwards (left, or held by the genus test) are counted as `input_samples_lost`.
  double input_containment = 2.0;
  /// A voxel of the leaf turns wet only where its wet Kuhn neighbours form one piece (kuhn_link_components),
  /// which cannot raise the front's genus: a sheet thinning below a voxel then retracts from its rim instead
  /// of opening holes, while a thinning neck is still cut, so handles close by themselves. This is the
  /// paper's rule for its surgery (Section 2.9: faces are removed only if the genus decreases) as a local
  /// test. The clamps and containments, which correct the flow, may not change the topology at all.
  bool keep_genus = true;
  /// Free-surface extraction.
  SurfaceExtraction extraction = SurfaceExtraction::MarchingTetrahedra;
  /// volumeToMesh adaptivity in [0, 1] (extraction VolumeToMesh only): 0 keeps one vertex per boundary voxel.
  double mesh_adaptivity = 0.0;
};

/// The level-set options' table (flow/option_table.hpp): key, flag, help and allowed range of each.
template <class O, class V>
std::enable_if_t<std::is_same_v<std::remove_const_t<O>, LevelSetOptions>> visit_options(O& o, V&& v) {
  using R = OptionRange;
  v(OptionSpec{"original_resolution", "--ls-original-resolution",
               "Voxels across the input's largest extent of the original-coordinates grid the flow starts on (0: "
               "start on the inverted grid)",
               R::at_least(0)},
    o.original_resolution);
  v(OptionSpec{"potential_coarsening", "--ls-potential-coarsening",
               "On the original-coordinates grid, the potential's lattice is this many front voxels apart",
               R::closed(1, 3)},
    o.potential_coarsening);
  v(OptionSpec{"resolution", "--ls-resolution", "Voxels across the inverted domain's largest extent", R::at_least(16)},
    o.resolution);
  v(OptionSpec{"coarsen_to", "--ls-coarsen-to", "Fraction of the resolution the domain spans after a coarsening",
               R::open(0.5, 1)},
    o.coarsen_to);
  v(OptionSpec{"band_half_width", "--ls-band", "Narrow-band half width in voxels", R::at_least(3)},
    o.band_half_width);
  v(OptionSpec{"time_order", "--ls-time-order", "1: forward Euler, 2: Heun (two potential solves per step)",
               R::closed(1, 2)},
    o.time_order);
  v(OptionSpec{"scheme", "--ls-scheme", "Upwind scheme of the advection: first (Godunov) or weno5 (HJ-WENO5)"},
    o.scheme,
    OptionChoices<AdvectionScheme>{{"first", AdvectionScheme::FirstOrder}, {"weno5", AdvectionScheme::Weno5}});
  v(OptionSpec{"solver_tolerance", "--ls-tolerance", "Relative residual of the potential solve", R::open(0, 1)},
    o.solver_tolerance);
  v(OptionSpec{"solver_max_iterations", "--ls-max-iterations", "Iteration cap of one potential solve",
               R::at_least(1)},
    o.solver_max_iterations);
  v(OptionSpec{"max_front_move", "--ls-max-front-move",
               "Largest front move per velocity evaluation, in voxels; steps are split into sub-steps to keep it",
               R::positive()},
    o.max_front_move);
  v(OptionSpec{"theta_min", "--ls-theta-min", "Lower bound of the interface fraction in the Dirichlet stencil",
               R::open(0, 0.5)},
    o.theta_min);
  v(OptionSpec{"min_front_move", "--ls-min-front-move",
               "Smallest front move per sub-step, in voxels (keeps consecutive fronts strictly ordered)",
               R{0, 0.1, false, true}},
    o.min_front_move);
  v(OptionSpec{"leaf_separation", "--ls-leaf-separation",
               "Smallest gap between consecutive fronts per step, in units of h^2/R (keeps vertex-wise inverted "
               "leaves from crossing; 0 turns it off)",
               R::closed(0, 10)},
    o.leaf_separation);
  v(OptionSpec{"input_containment", "--ls-input-containment",
               "After the first step the front encloses the input's image; a region of the input more than a "
               "voxel outside it (a gap the grid filled) is opened only if it lies within this many voxels; 0 "
               "turns it off",
               R::closed(0, 2)},
    o.input_containment);
  v(OptionSpec{"keep_genus", "--ls-keep-genus",
               "A voxel of the leaf turns wet only where that cannot raise the front's genus (a thinning sheet "
               "retracts from its rim instead of opening holes; handles still close); 0 lets the flow open them"},
    o.keep_genus);
  v(OptionSpec{"extraction", "--ls-extraction",
               "Free-surface extraction: tets (marching tetrahedra: fronts ordered on one grid give leaves that do "
               "not cross) or vdb (volumeToMesh, about a third of the triangles)"},
    o.extraction,
    OptionChoices<SurfaceExtraction>{{"tets", SurfaceExtraction::MarchingTetrahedra},
                                     {"vdb", SurfaceExtraction::VolumeToMesh}});
  v(OptionSpec{"mesh_adaptivity", "--ls-adaptivity", "volumeToMesh adaptivity in [0, 1] (--ls-extraction vdb)",
               R::closed(0, 1)},
    o.mesh_adaptivity);
}

/// The backend with `options`; throws UsageError when an option is out of range.
std::unique_ptr<FlowBackend> make_levelset_backend(const LevelSetOptions& options = {});

}  // namespace foliate
