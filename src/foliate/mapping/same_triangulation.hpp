#pragma once
// Same-triangulation leaves (paper, Section 2.7, end): every leaf gets the input's connectivity by projecting
// the vertex set leaf by leaf, outermost to innermost, each leaf receiving the set projected on the previous
// one. Works on the leaves of either backend (they are plain meshes in original coordinates).
#include <filesystem>
#include <string>
#include <vector>

#include "foliate/core/progress.hpp"
#include "foliate/core/stats.hpp"
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

enum class Projection {
  /// Along the inward vertex normal of the previous projected leaf (first hit), falling back to the closest
  /// point when the ray misses or lands much farther than the closest point. The flow moves a leaf along its
  /// normal (u_n, Section 2.7; the inversion is conformal), so this follows the flow's own trajectories.
  normal_ray,
  /// The closest point on the next leaf. The default: consecutive leaves are close, so the vertex barely moves;
  /// it folds only where a leaf shrinks a lot (retracting fingers, whose vertices crowd into the tip). On
  /// hand.off's level-set leaves it gives the fewest flipped triangles (docs/mapping.md, "Transports").
  closest_point,
  /// Along the ray from the injection point through the vertex: a bijection between star-shaped leaves, but
  /// where the ray grazes a leaf a small step of the leaf is a long move along it.
  radial,
};

struct SameTriangulationOptions {
  Projection projection = Projection::closest_point;
  /// normal_ray: a hit farther than this multiple of the closest-point distance falls back to the closest point.
  double max_ray_factor = 4.0;
  /// Rounds of local untangling after each projection: vertices of flipped or degenerate triangles and their
  /// neighbours (one more ring per round) move towards their neighbours' centroid, in the leaf's tangent
  /// plane, and are snapped back onto the leaf. 0 keeps the raw projection.
  int untangle_rounds = 8;
  /// Weight of the move towards the centroid in one untangling round (0..1).
  double untangle_step = 0.5;
  /// A projected triangle whose area is below this fraction of the input's mean face area is degenerate.
  double degenerate_area = 1e-6;
  /// Samples per surface for the fit distances (metrics/distance.hpp); 0 skips the fit measurement.
  int fit_samples = 20000;
  /// Containment of each projected leaf in the previous one: a vertex outside it, or on a triangle that
  /// meets it, is pulled back from its projection towards `containment_depth` times the input's
  /// bounding-box diagonal inside its previous position, halfway more each round it is still involved and
  /// all the way from round `containment_rounds` on (then the rings around what still crosses follow for
  /// 3 more rounds). The state with the fewest crossings is kept. 0 rounds keeps the raw projection.
  int containment_rounds = 6;
  double containment_depth = 1e-4;
  /// Check geometric nesting of consecutive projected leaves (metrics/nesting.hpp).
  bool check_nesting = true;
  /// Polled before every leaf's projection and fit measure (throws Interrupted); none when null.
  Interrupter* interrupter = nullptr;
};

/// How well one projected leaf fits the leaf it was projected on. Distances are relative to the input's
/// bounding-box diagonal.
struct LeafFit {
  double max_distance = 0.0;   ///< symmetric sampled Hausdorff distance, projected mesh vs leaf
  double mean_distance = 0.0;  ///< symmetric sampled mean distance
  int flipped = 0;      ///< projected triangles whose normal opposes the leaf's normal where they lie
  int degenerate = 0;   ///< projected triangles with (near) zero area
  int ray_fallbacks = 0;  ///< normal_ray/radial: vertices that fell back to the closest point
  int untangled_vertices = 0;  ///< vertices moved by the untangling rounds
  int contained_vertices = 0;  ///< vertices pulled back towards the previous projected leaf
  double containment_move = 0.0;  ///< the largest of those moves, relative to the diagonal
};

struct SameTriangulation {
  /// One mesh per input leaf, outermost to innermost, all with the input's faces; leaves[0] is the input.
  std::vector<SurfaceMesh> leaves;
  std::vector<LeafFit> fit;        ///< per leaf; fit[0] is all zero
  int nesting_violations = -1;     ///< consecutive projected leaves not nested; -1 when not checked
  std::vector<int> non_nested;     ///< k such that leaves k and k+1 are not nested
  Stats stats;
};

/// Projects the vertices of `input` onto `leaves_outer_to_inner[1]`, the result onto `[2]`, and so on.
/// `leaves_outer_to_inner[0]` is the input boundary itself (as `Foliation::leaves` gives it); it is not
/// projected on. `injection_point` (original coordinates) is used by Projection::radial only. `kept`
/// (increasing indices into the leaves, starting at 0) selects the leaves returned, measured and checked
/// for nesting, so that the vertices can be carried through every flow step while only the written leaves
/// come out; empty keeps them all. Throws InvalidInput for an empty input or leaf, UsageError for a bad
/// `kept`.
SameTriangulation project_same_triangulation(const SurfaceMesh& input,
                                             const std::vector<SurfaceMesh>& leaves_outer_to_inner,
                                             const Vec3& injection_point,
                                             const SameTriangulationOptions& options = {},
                                             const std::vector<int>& kept = {});

/// Contains every leaf of a same-triangulation sequence in the one before it, as project_same_triangulation
/// does after each projection (`containment_rounds`, `containment_depth`). For sequences made otherwise, such
/// as resample_by_volume_fraction's blends, which cross where the prisms between two leaves are folded.
/// Returns per leaf the contained vertices and the largest move (index 0 is never moved).
std::vector<LeafFit> contain_sequence(std::vector<SurfaceMesh>& leaves_outer_to_inner,
                                      const SameTriangulationOptions& options = {});

/// Enclosed volume of each leaf divided by the first leaf's.
std::vector<double> volume_fractions(const std::vector<SurfaceMesh>& leaves_outer_to_inner);

/// Same-triangulation leaves at the given enclosed-volume fractions (each in [fraction of the last leaf, 1],
/// decreasing): a fraction between those of leaves k and k+1 gives the blend (1 - s) leaf_k + s leaf_{k+1}
/// (a surface inside the prism layer between them) with s solved for the volume by bisection. UsageError for
/// a fraction out of range.
std::vector<SurfaceMesh> resample_by_volume_fraction(const std::vector<SurfaceMesh>& same_triangulation_leaves,
                                                     const std::vector<double>& fractions);

/// `count` fractions from 1 down to `last`, evenly spaced: the common leaf sequence of a volumetric map.
std::vector<double> even_fractions(int count, double last);

/// The input's texture coordinates for a leaf written into `out_dir`: UVs and material unchanged, the
/// `mtllib` path rewritten relative to `out_dir` so it still names the input's material file (which lives
/// next to the input, in `input_dir`).
TextureCoords texture_for_folder(const TextureCoords& input_uv, const std::filesystem::path& input_dir,
                                 const std::filesystem::path& out_dir);

}  // namespace foliate
