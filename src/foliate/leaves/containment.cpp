// The only translation unit of the leaf stage that includes CGAL's corefinement (slow to compile).
#include "foliate/leaves/containment.hpp"

#include <algorithm>
#include <numeric>
#include <optional>
#include <tuple>

#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>

#include "foliate/core/errors.hpp"
#include "foliate/mesh/cgal_bridge.hpp"
#include "foliate/mesh/detail/corefinement_interrupt.hpp"
#include "foliate/mesh/detail/polling_point_map.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/metrics/distance.hpp"
#include "foliate/metrics/nesting.hpp"

namespace foliate {
namespace {

using Mesh = CgalMesh;
namespace PMP = CGAL::Polygon_mesh_processing;

Mesh to_cgal(const SurfaceMesh& m) { return to_cgal_mesh(m, "leaf containment"); }

/// CGAL's autorefinement and corefinement number the vertices they make in an order that changes from process
/// to process (the same leaf with two vertices swapped, in two runs of the default shape: 2026-12-20). In
/// lexicographic order, with each face rotated to start at its smallest index, two runs write the same leaves.
SurfaceMesh from_cgal(const Mesh& m) {
  const SurfaceMesh raw = from_cgal_mesh(m, "leaf containment");
  std::vector<int> order(raw.vertices.size());
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](int v) {
    const Vec3& p = raw.vertices[v];
    return std::make_tuple(p.x(), p.y(), p.z(), v);
  };
  std::sort(order.begin(), order.end(), [&](int a, int b) { return key(a) < key(b); });
  SurfaceMesh out;
  std::vector<int> rank(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    rank[order[i]] = int(i);
    out.vertices.push_back(raw.vertices[order[i]]);
  }
  for (const Face& f : raw.faces) {
    Face g{rank[f[0]], rank[f[1]], rank[f[2]]};
    std::rotate(g.begin(), std::min_element(g.begin(), g.end()), g.end());  // keeps the orientation
    out.faces.push_back(g);
  }
  std::sort(out.faces.begin(), out.faces.end());
  return out;
}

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

/// CGAL's does_self_intersect, polling `interrupter` (it takes seconds on leaves of a million faces).
bool self_intersects(const Mesh& m, Interrupter& interrupter) {
  detail::PointReadPoll poll{&interrupter, "leaf containment (self-intersection test)"};
  return PMP::does_self_intersect(m, CGAL::parameters::vertex_point_map(detail::PollingPointMap(m, poll)));
}

/// kEveryVertex, polling `interrupter`.
NestingOptions every_vertex(Interrupter& interrupter) {
  NestingOptions o = kEveryVertex;
  o.interrupter = &interrupter;
  return o;
}

OffsetUnits offset_units(const SurfaceMesh& leaf, double gap, int steps, Interrupter& interrupter) {
  OffsetUnits u;
  std::vector<char> fold;
  u.direction = offset_directions(leaf, fold);
  for (int attempt = 0; attempt < 7 && u.strict == 0; ++attempt, gap /= 4) {
    if (self_intersects(to_cgal(inward_offset(leaf, u.direction, steps * gap)), interrupter)) continue;
    if (u.loose == 0) u.loose = gap;
    if (check_nesting(leaf, inward_offset(leaf, u.direction, gap), every_vertex(interrupter)).nested()) {
      u.strict = gap;
    }
  }
  return u;
}

/// Smooths away the local folds of `leaf` (faces within a few rings of each other that intersect, where the
/// flow's fronts folded: dino.off's leaves 1 to 3 with --fem-remesh-every 1 have 75, 11 and 6 such pairs, all
/// within two rings): the vertices of intersecting faces and their rings, one more ring per round, move halfway
/// to their neighbours' centroid, until the leaf no longer intersects itself (at most `rounds` rounds).
/// Returns the rounds it took (0: the leaf did not intersect itself), or -1 when it did not succeed; `leaf`
/// keeps the last state either way.
int unfold(SurfaceMesh& leaf, int rounds, Interrupter& interrupter) {
  const std::vector<std::vector<int>> ring = vertex_neighbours(leaf);
  for (int round = 0; round <= rounds; ++round) {
    std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
    const Mesh m = to_cgal(leaf);
    detail::PointReadPoll poll{&interrupter, "leaf containment (self-intersection test)"};
    PMP::self_intersections(m, std::back_inserter(pairs),
                            CGAL::parameters::vertex_point_map(detail::PollingPointMap(m, poll)));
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

/// The boundary of the region `leaf` encloses once, by CGAL's autorefinement
/// (Polygon_mesh_processing::experimental::autorefine_and_remove_self_intersections) of the leaf, reversed if
/// `reversed`; empty when it fails or is not acceptable (untangle).
std::optional<SurfaceMesh> autorefined(const SurfaceMesh& leaf, bool reversed, double volume_tolerance,
                                       Interrupter& interrupter) {
  SurfaceMesh oriented = leaf;
  if (reversed) flip_orientation(oriented);
  Mesh m = to_cgal(oriented);
  const detail::InterruptingVisitor<Mesh> visitor(interrupter, "leaf containment (autorefinement)");
  try {
    if (!PMP::experimental::autorefine_and_remove_self_intersections(m, CGAL::parameters::visitor(visitor))) {
      return std::nullopt;
    }
  } catch (const Interrupted&) {
    throw;
  } catch (const std::exception&) {
    return std::nullopt;
  }
  // The inside-out pockets come out as small components of their own; a tube that crossed itself can split
  // the region into large ones (knot1.off), which are all kept.
  const double volume = enclosed_volume(leaf);
  auto component = m.add_property_map<Mesh::Face_index, std::size_t>("f:component").first;
  const std::size_t count = PMP::connected_components(m, component);
  std::vector<double> part(count, 0.0);
  for (const Mesh::Face_index f : m.faces()) {
    const auto h = m.halfedge(f);
    const auto a = m.point(m.source(h)) - CGAL::ORIGIN;
    const auto b = m.point(m.target(h)) - CGAL::ORIGIN;
    const auto c = m.point(m.target(m.next(h))) - CGAL::ORIGIN;
    part[component[f]] += (reversed ? -1.0 : 1.0) * CGAL::scalar_product(a, CGAL::cross_product(b, c)) / 6;
  }
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < count; ++i) {
    if (part[i] > volume_tolerance * std::abs(volume)) keep.push_back(i);
  }
  PMP::keep_connected_components(m, keep, component);
  m.remove_property_map(component);
  m.collect_garbage();
  if (m.is_empty() || !CGAL::is_closed(m)) return std::nullopt;
  // Where the crossed sides touch, the result pinches at a vertex (the builtin torus's leaves 3 and 4): the
  // vertex is split into one per umbrella, each moved a tenth of the way to its own ring's centroid.
  std::vector<std::vector<Mesh::Vertex_index>> pinches;
  PMP::duplicate_non_manifold_vertices(m, PMP::parameters::output_iterator(std::back_inserter(pinches)));
  for (const auto& copies : pinches) {
    for (const Mesh::Vertex_index v : copies) {
      CgalKernel::Vector_3 sum(0, 0, 0);
      int ring = 0;
      for (const Mesh::Vertex_index w : CGAL::vertices_around_target(m.halfedge(v), m)) {
        sum += m.point(w) - CGAL::ORIGIN;
        ++ring;
      }
      if (ring > 0) m.point(v) = m.point(v) + 0.1 * (CGAL::ORIGIN + sum / ring - m.point(v));
    }
  }
  if (self_intersects(m, interrupter)) return std::nullopt;
  SurfaceMesh result = from_cgal(m);
  if (reversed) flip_orientation(result);
  if (genus(result) != genus(leaf) || connected_components(result) != connected_components(leaf) ||
      !(std::abs(enclosed_volume(result) - volume) <= volume_tolerance * std::abs(volume))) {
    return std::nullopt;
  }
  return result;
}

/// Replaces `leaf`, whose self-intersections the smoothing did not remove, by the boundary of the region it
/// encloses once (thin parts whose two sides passed through each other, dino.off's limbs at leaves 1 and 2:
/// the regions between the crossed sides are enclosed -1 times and drop out; eight.off's collapsed handles).
/// Which side of the faces CGAL 5.5's autorefinement keeps is not fixed (measured: given outward, dino.off's
/// leaves keep only their inside-out pockets, eight.off's leaves 5 to 7 their body), so the leaf is tried
/// reversed, then as given. A result is accepted only as a closed 2-manifold without self-intersections, of the
/// leaf's genus and number of components (a cut that opens or closes a handle would hide the flow), whose
/// enclosed volume differs from the leaf's by at most `volume_tolerance` (relative); otherwise `leaf` is left
/// as it was and false returned.
bool untangle(SurfaceMesh& leaf, double volume_tolerance, Interrupter& interrupter) {
  for (const bool reversed : {true, false}) {
    if (std::optional<SurfaceMesh> r = autorefined(leaf, reversed, volume_tolerance, interrupter)) {
      leaf = std::move(*r);
      return true;
    }
  }
  return false;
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
    if (check_nesting(offset, out.mesh, every_vertex(interrupter)).nested()) continue;
    Mesh a = to_cgal(offset), b = to_cgal(out.mesh), result;
    bool ok = false;
    const detail::InterruptingVisitor<Mesh> visitor(interrupter, "leaf containment (clip)");
    try {
      ok = PMP::corefine_and_compute_intersection(a, b, result, CGAL::parameters::visitor(visitor));
    } catch (const Interrupted&) {
      throw;
    } catch (const std::exception&) {
      ok = false;
    }
    if (!ok || result.number_of_faces() == 0) {
      out.failure = "the intersection with leaf " + std::to_string(j) + " failed";
      continue;
    }
    out.mesh = from_cgal(result);
    ++out.cuts;
  }
  return out;
}

}  // namespace

void check_options(const ContainmentOptions& options) {
  if (!(options.gap > 0)) throw UsageError("leaf containment: the gap must be positive");
  if (options.unfold_rounds < 0) throw UsageError("leaf containment: unfold_rounds cannot be negative");
  if (!(options.untangle_volume_tolerance >= 0)) {
    throw UsageError("leaf containment: untangle_volume_tolerance cannot be negative");
  }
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
    // Before the nesting check too: on large leaves it alone takes a second.
    if (interrupter.wasInterrupted()) throw Interrupted("leaf containment was interrupted");
    if (check_nesting(leaves[k - 1], leaves[k], every_vertex(interrupter)).nested()) continue;
    const int unfold_rounds = unfold(raw[k], options.unfold_rounds, interrupter);
    if (unfold_rounds < 0) {
      raw[k] = original[k];
      r.untangled = untangle(raw[k], options.untangle_volume_tolerance, interrupter);
      if (!r.untangled) {
        r.failure = "the leaf intersects itself beyond local folds, and its autorefinement changes its genus, "
                    "its components or its volume";
        continue;
      }
      // Where the crossed sheets were cut off, the untangled leaf has creases with no inward offset direction,
      // and its successors' offsets of it cross it there (dino.off stopped at step 9: leaves 3 and 5 stayed
      // crossed behind untangled leaves with 8 and 12 such vertices). Flattened where that keeps it free of
      // self-intersections.
      if (options.flatten_untangled) {
        SurfaceMesh flattened = raw[k];
        flatten_folds(flattened);
        if (flattened.vertices != raw[k].vertices && !self_intersects(to_cgal(flattened), interrupter)) {
          raw[k] = std::move(flattened);
        }
      }
    }
    r.unfolded = unfold_rounds > 0;
    leaves[k] = raw[k];
    for (int j = 0; j < k; ++j) {
      if (!units_ready[j]) units[j] = offset_units(raw[j], options.gap * diag, n - 1 - j, interrupter);
      units_ready[j] = 1;
    }
    // The loose offsets clip against every predecessor; where one of them crosses its own leaf (a fold) the
    // clipped leaves can inherit that crossing from each other (hand.off), and then the strict offsets,
    // which skip such a predecessor, are tried instead.
    Clipped c = clip(raw[k], k, raw, units, false, interrupter);
    bool nested = check_nesting(leaves[k - 1], c.mesh, every_vertex(interrupter)).nested();
    if (!nested) {
      Clipped s = clip(raw[k], k, raw, units, true, interrupter);
      nested = check_nesting(leaves[k - 1], s.mesh, every_vertex(interrupter)).nested();
      if (nested) c = std::move(s);
    }
    // The clipping is a safety net for round-off: a cut that splits the leaf or opens or closes a handle would
    // hide a flow that went wrong there, so the leaf is then written as the flow gave it.
    if (c.cuts > 0 && (genus(c.mesh) != genus(raw[k]) ||
                       connected_components(c.mesh) != connected_components(raw[k]))) {
      r.failure = "clipping it to its predecessors would change its genus or its components";
    } else {
      r.cuts = c.cuts;
      if (!nested) r.failure = c.failure.empty() ? "the clipped leaf still crosses the previous one" : c.failure;
      if (r.cuts > 0) leaves[k] = std::move(c.mesh);
    }
    if (r.changed()) {
      DistanceOptions d;
      d.samples = options.distance_samples;
      d.interrupter = &interrupter;
      r.distance = surface_distance(leaves[k], original[k], d).hausdorff / diag;
    }
  }
  return result;
}

}  // namespace foliate
