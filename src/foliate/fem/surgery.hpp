#pragma once
// Surgery past flow singularities on high-genus shapes (paper, Section 2.9): degenerate faces of the evolving
// free surface are counted every step, the t1/t2 rule decides when to remove them, and the removal is applied
// only when the surface's genus drops; the openings are filled so that the surface is closed again. The FEM
// backend also cuts where a sub-step would make the surface pass through itself (SurgeryOptions::contact).
// docs/fem.md ("High genus") gives the measurements behind the defaults.
#include <string>
#include <vector>

#include "foliate/core/progress.hpp"
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

/// Which faces are degenerate (Section 2.9 lists both).
enum class SurgeryCriterion {
  Off,   ///< no surgery: a genus > 0 input keeps its genus and the flow ends at its singularity
  Area,  ///< face area below theta
  Sdf,   ///< shape diameter function below mu
};

/// Rings of neighbours added to the faces an update would make intersect, one at a time, until removing them
/// lowers the genus: contact begins as two small patches on the two sides of a thread, and the cut needs the
/// band around it.
constexpr int kContactRings = 3;

/// "off", "area" or "sdf".
std::string to_string(SurgeryCriterion c);

struct SurgeryOptions {
  SurgeryCriterion criterion = SurgeryCriterion::Sdf;
  /// Area criterion: a face is degenerate when its area on the leaf (the free surface inverted back to
  /// normalized coordinates, where the remesher keeps faces uniform) is below theta times the leaf's total area.
  /// Dimensionless, so it means the same at every size of the leaf (paper range 1e-7 to 1e-5).
  double theta = 1e-5;
  /// SDF criterion: a face is degenerate when the shape diameter of the unflooded solid at the face (CGAL SDF,
  /// rays into the leaf, i.e. the free surface inverted back to normalized coordinates) is below mu times the
  /// leaf's bounding-box diagonal (paper range 5e-3 to 2e-2).
  double mu = 1e-2;
  /// t1: the least number of degenerate faces removed at once (the rule acts only when d > t1).
  int t1 = 5;
  /// t2: the most degenerate faces allowed to exist unhandled (d > t2 removes at once).
  int t2 = 100;
  /// Steps in a row with more than t2 degenerate faces whose removal would not lower the genus, after which the
  /// run ends with a SolverError: a singularity the heuristic cannot resolve (the paper's spring, Fig. 9). The
  /// paper says what d > t2 triggers, not what happens when that removal is refused; elephant.off has such
  /// counts (over 400) on steps 1 to 3 and a removal that lowers the genus at step 4.
  int patience = 10;
  /// Cut a handle where the free surface would pass through itself (an addition to Section 2.9, whose criteria
  /// are evaluated once per step): while the genus is above 0, every sub-step's update is tested for
  /// self-intersections of the leaf, and when it has some, the update is taken back and the faces it would make
  /// intersect, with the criterion's degenerate faces, grown by up to kContactRings rings, are removed from the
  /// surface before it, if that lowers the genus and the filled surface does not intersect itself. A collapsing
  /// handle's sides otherwise cross several sub-steps before its faces count as degenerate.
  bool contact = true;
  /// Rays per face of the SDF (CGAL's default 25) and their cone's opening angle in radians (CGAL: 2 pi / 3).
  int sdf_rays = 25;
  double sdf_cone_angle = 2.0943951023931953;
};

/// The decision rule of Section 2.9, fed with the count d of degenerate faces once per evolution iteration:
/// when d > t1, wait while d has increased from the previous iteration and d < t2; remove all degenerate faces
/// when d > t2 or when d has remained the same as in the previous iteration. Cases the paper leaves open are
/// waits: d <= t1, d decreased (below t2), and d == t2 after an increase.
class SurgeryRule {
 public:
  /// UsageError unless 0 <= t1 < t2.
  SurgeryRule(int t1, int t2);
  /// Records d for this iteration and returns whether the degenerate faces are to be removed now.
  bool remove(int d);
  /// Forgets the previous count (after a surgery the surface is a new one).
  void reset() { previous_ = -1; }
  /// The count it remembers, and setting it back, for a stored flow state (flow/checkpoint.hpp).
  int previous() const { return previous_; }
  void set_previous(int d) { previous_ = d; }

 private:
  int t1_, t2_;
  int previous_ = -1;  ///< d of the previous iteration, -1 before the first
};

/// The degenerate faces of a closed free surface (inverted coordinates) by `options.criterion` (not Off).
struct DegenerateFaces {
  std::vector<int> faces;            ///< indices into surface.faces, ascending
  SurgeryCriterion criterion = SurgeryCriterion::Area;  ///< the one used (Area when the SDF fell back)
  std::string warning;               ///< why the SDF was not used, when it fell back; else empty
};

/// Counts the degenerate faces. The SDF input is validated first (closed, finite, no zero-area face, CGAL's
/// preconditions, since upstream reports crashes on such meshes); on invalid input or a CGAL exception the area
/// criterion is used instead and `warning` says why. The SDF (a second or more on 10^5 faces) polls
/// `interrupter`, when given, every 256 faces; a request to stop throws foliate::Interrupted.
DegenerateFaces find_degenerate_faces(const SurfaceMesh& surface, const SurgeryOptions& options,
                                      Interrupter* interrupter = nullptr);

/// Result of removing faces from a closed surface and filling the openings.
struct SurgeryResult {
  bool applied = false;    ///< the genus dropped, `surface` is the new closed surface
  int genus_before = 0;
  int genus_after = 0;     ///< of the closed surface the removal would give (also when not applied)
  int faces_removed = 0;   ///< the faces asked for plus those removed to keep the rest manifold and connected
  int faces_cut_off = 0;   ///< of those, the faces of the smaller pieces the removal cut off from the rest
  int holes = 0;           ///< openings filled
  SurfaceMesh surface;     ///< when applied: closed, one component, outward-oriented like the input
};

/// Removes `faces` from the closed, connected `surface`, then (only if the closed surface obtained by filling
/// the openings has a lower genus) fills every opening with CGAL's triangulate_refine_and_fair_hole (Section
/// 2.9: "removal ... only if the genus after the removal will decrease"). Removed regions are grown until the
/// remaining faces form one edge-connected manifold surface with boundary (a vertex where removed faces meet
/// only at a corner is removed with its faces; smaller pieces cut off are dropped). SolverError when the
/// filling fails.
SurgeryResult remove_and_fill(const SurfaceMesh& surface, const std::vector<int>& faces);

}  // namespace foliate
