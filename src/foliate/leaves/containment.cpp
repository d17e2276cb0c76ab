// The only translation unit of the leaf stage that includes CGAL's corefinement (slow to compile).
#include "foliate/leaves/containment.hpp"

#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>

#include "foliate/core/errors.hpp"
#include "foliate/mesh/detail/cgal_mesh.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/metrics/distance.hpp"
#include "foliate/metrics/nesting.hpp"

namespace foliate {
namespace {

using Mesh = detail::CgalMesh;
namespace PMP = CGAL::Polygon_mesh_processing;

Mesh to_cgal(const SurfaceMesh& m) { return detail::to_cgal_mesh(m, "leaf containment"); }

/// `leaf` with every vertex moved `distance` against its offset direction (mesh/measures.hpp: positive
/// against every incident face, so that the offset lies inside the leaf also at creases).
SurfaceMesh inward_offset(const SurfaceMesh& leaf, const std::vector<Vec3>& normal, double distance) {
  SurfaceMesh out = leaf;
  for (std::size_t v = 0; v < out.vertices.size(); ++v) out.vertices[v] -= distance * normal[v];
  return out;
}

/// The offset units of a leaf (one per leaf, so that its offsets by 1, 2, ... units nest in each other).
struct OffsetUnits {
  std::vector<Vec3> direction;  ///< mesh/measures.hpp's offset_directions
  /// `gap`, quartered (up to six times) while the offset by the most units needed intersects itself (a crease
  /// sharper than that distance allows); 0 when even then it does.
  double loose = 0.0;
  /// The same, and the offset by one unit strictly inside the leaf; 0 when none is. At a vertex where no
  /// direction is positive against all incident faces (a fold or a needle-sharp cone: hand.off has 3, dino.off
  /// and homer.off 1) every offset crosses the leaf locally.
  double strict = 0.0;
};

OffsetUnits offset_units(const SurfaceMesh& leaf, double gap, int steps) {
  OffsetUnits u;
  std::vector<char> fold;
  u.direction = offset_directions(leaf, fold);
  for (int attempt = 0; attempt < 7 && u.strict == 0; ++attempt, gap /= 4) {
    if (PMP::does_self_intersect(to_cgal(inward_offset(leaf, u.direction, steps * gap)))) continue;
    if (u.loose == 0) u.loose = gap;
    if (check_nesting(leaf, inward_offset(leaf, u.direction, gap), 1 << 30).nested()) u.strict = gap;
  }
  return u;
}

/// Smooths away the local folds of `leaf` (faces within a few rings of each other that intersect, where the
/// flow's fronts folded: dino.off's leaves 1 to 3 with --fem-remesh-every 1 have 75, 11 and 6 such pairs, all
/// within two rings): the vertices of intersecting faces and their rings, one more ring per round, move halfway
/// to their neighbours' centroid, until the leaf no longer intersects itself (at most `rounds` rounds).
/// Returns the rounds it took (0: the leaf did not intersect itself), or -1 when it did not succeed; `leaf`
/// keeps the last state either way.
int unfold(SurfaceMesh& leaf, int rounds) {
  const std::vector<std::vector<int>> ring = vertex_neighbours(leaf);
  for (int round = 0; round <= rounds; ++round) {
    std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
    PMP::self_intersections(to_cgal(leaf), std::back_inserter(pairs));
    if (pairs.empty()) return round;
    if (round == rounds) break;
    std::vector<char> moves(leaf.vertices.size(), 0);
    for (const auto& [a, b] : pairs) {
      for (const Mesh::Face_index f : {a, b}) {
        for (int v : leaf.faces[std::size_t(f)]) moves[v] = 1;
      }
    }
    for (int grow = 0; grow <= round; ++grow) grow_by_one_ring(moves, ring);
    std::vector<Vec3> next = leaf.vertices;
    for (std::size_t v = 0; v < next.size(); ++v) {
      if (!moves[v] || ring[v].empty()) continue;
      Vec3 centroid = Vec3::Zero();
      for (int w : ring[v]) centroid += leaf.vertices[w];
      next[v] = 0.5 * (next[v] + centroid / double(ring[v].size()));
    }
    leaf.vertices.swap(next);
  }
  return -1;
}

struct Clipped {
  SurfaceMesh mesh;
  int cuts = 0;
  std::string failure;
};

/// Leaf k (`leaf`) intersected with the inward offsets of raw[k - 1], ..., raw[0] by 1, 2, ... of their units,
/// each only where it is not already inside; strict or loose units.
Clipped clip(const SurfaceMesh& leaf, int k, const std::vector<SurfaceMesh>& raw, const std::vector<OffsetUnits>& units,
             bool strict, Interrupter& interrupter) {
  Clipped out{leaf, 0, {}};
  for (int j = k - 1; j >= 0; --j) {
    if (interrupter.wasInterrupted()) throw Interrupted("leaf containment was interrupted");
    const double unit = strict ? units[j].strict : units[j].loose;
    if (unit == 0) {
      out.failure = "no inward offset of leaf " + std::to_string(j) + " lies inside it without intersecting itself";
      continue;
    }
    const SurfaceMesh offset = inward_offset(raw[j], units[j].direction, double(k - j) * unit);
    if (check_nesting(offset, out.mesh, 1 << 30).nested()) continue;
    Mesh a = to_cgal(offset), b = to_cgal(out.mesh), result;
    bool ok = false;
    try {
      ok = PMP::corefine_and_compute_intersection(a, b, result);
    } catch (const std::exception&) {
      ok = false;
    }
    if (!ok || result.number_of_faces() == 0) {
      out.failure = "the intersection with leaf " + std::to_string(j) + " failed";
      continue;
    }
    out.mesh = detail::from_cgal_mesh(result, "leaf containment");
    ++out.cuts;
  }
  return out;
}

}  // namespace

void check_options(const ContainmentOptions& options) {
  if (!(options.gap > 0)) throw UsageError("leaf containment: the gap must be positive");
  if (options.unfold_rounds < 0) throw UsageError("leaf containment: unfold_rounds cannot be negative");
  if (options.distance_samples < 1) throw UsageError("leaf containment: distance_samples must be at least 1");
}

std::vector<LeafContainment> contain_leaves(std::vector<SurfaceMesh>& leaves, const ContainmentOptions& options,
                                            Interrupter& interrupter) {
  check_options(options);
  std::vector<LeafContainment> result(leaves.size());
  if (leaves.size() < 2) return result;
  const double diag = bounding_box(leaves.front()).diagonal();
  const std::vector<SurfaceMesh> original = leaves;
  // The leaves as they are offset for their successors: unclipped, but with the local folds of those that
  // needed clipping smoothed away (no Boolean operation applies to a surface that intersects itself).
  std::vector<SurfaceMesh> raw = leaves;
  const int n = int(leaves.size());
  std::vector<OffsetUnits> units(n);
  std::vector<char> units_ready(n, 0);  // computed when a successor first needs them
  for (int k = 1; k < n; ++k) {
    LeafContainment& r = result[k];
    if (check_nesting(leaves[k - 1], leaves[k], 1 << 30).nested()) continue;
    if (interrupter.wasInterrupted()) throw Interrupted("leaf containment was interrupted");
    const int unfold_rounds = unfold(raw[k], options.unfold_rounds);
    if (unfold_rounds < 0) {
      raw[k] = original[k];
      r.failure = "the leaf intersects itself beyond local folds";
      continue;
    }
    r.unfolded = unfold_rounds > 0;
    leaves[k] = raw[k];
    for (int j = 0; j < k; ++j) {
      if (!units_ready[j]) units[j] = offset_units(raw[j], options.gap * diag, n - 1 - j);
      units_ready[j] = 1;
    }
    // The loose offsets clip against every predecessor; where one of them crosses its own leaf (a fold) the
    // clipped leaves can inherit that crossing from each other (hand.off), and then the strict offsets,
    // which skip such a predecessor, are tried instead.
    Clipped c = clip(raw[k], k, raw, units, false, interrupter);
    bool nested = check_nesting(leaves[k - 1], c.mesh, 1 << 30).nested();
    if (!nested) {
      Clipped s = clip(raw[k], k, raw, units, true, interrupter);
      nested = check_nesting(leaves[k - 1], s.mesh, 1 << 30).nested();
      if (nested) c = std::move(s);
    }
    r.cuts = c.cuts;
    if (!nested) r.failure = c.failure.empty() ? "the clipped leaf still crosses the previous one" : c.failure;
    if (r.cuts > 0) leaves[k] = std::move(c.mesh);
    if (r.cuts > 0 || r.unfolded) {
      DistanceOptions d;
      d.samples = options.distance_samples;
      r.distance = surface_distance(leaves[k], original[k], d).hausdorff / diag;
    }
  }
  return result;
}

}  // namespace foliate
