#pragma once
// --repair: makes a mesh that validation rejects valid with CGAL, and says what it changed. Local repairs come
// first because they leave the rest of the surface bit for bit as given: holes filled
// (triangulate_refine_and_fair_hole), intersecting faces autorefined (the boundary of the region enclosed),
// the largest-volume component kept. When they do not give a valid mesh, the input (with its holes filled when
// they all were) is wrapped (alpha_wrap_3: watertight, manifold and free of self-intersections by
// construction, at a small offset) and the wrap's largest component kept. docs/input.md, "Repair".
#include "foliate/core/progress.hpp"
#include "foliate/input/validate.hpp"

namespace foliate {

struct RepairOptions {
  /// Off by default: a repaired input is not the mesh given, and a rejection is the clearer answer unless the
  /// user asks (exit 65 names the defect).
  bool enabled = false;
  /// A hole with more boundary edges is not filled locally (the wrap takes over): a large hole is missing
  /// geometry, not a gap, and its filling would be a guess. It also bounds the filling's cost (CGAL's fallback
  /// triangulation is cubic in the hole's size), which cannot poll the interrupter.
  int max_hole_edges = 200;
  /// An autorefinement that changes the enclosed volume by more than this fraction is refused (the wrap takes
  /// over): CGAL 5.5's can keep only the inside-out pockets (man.off: 29 of them, 4.6e-6 of its volume 0.0125),
  /// while a true union loses only the overlaps (two boxes overlapping by 2.8 % of their volume, camel.off 1e-5).
  double max_autorefine_volume_change = 0.1;
  /// The wrap's alpha (the smallest gap it closes and its detail) relative to the bounding-box diagonal.
  double wrap_alpha = 1.0 / 150;
  /// The wrap's offset from the input relative to the bounding-box diagonal (CGAL's usual alpha / 30).
  double wrap_offset = 1.0 / 4500;
  /// A wrap that encloses less than this many offsets times the input's area is a thin shell around a surface
  /// that bounds no solid (an open sheet): refused rather than foliated.
  double min_wrap_thickness = 4.0;
};

/// Validates `mesh` as validate() does; when that rejects it and `repair.enabled`, repairs it in place
/// (`report.repair` says how) and validates the result. Throws validation's InvalidInput, with the reason the
/// repair did not help appended, when the mesh stays invalid; a defect no geometric repair addresses (an index
/// out of range, a non-finite coordinate, an empty mesh) is rethrown as it was. Polls `interrupter` between
/// the repairs and inside the wrap.
ValidationReport validate_or_repair(SurfaceMesh& mesh, const ValidationOptions& validation,
                                    const RepairOptions& repair, Interrupter& interrupter);

}  // namespace foliate
