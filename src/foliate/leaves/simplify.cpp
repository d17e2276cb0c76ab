// The leaf stage's only translation unit with CGAL's edge collapse (Surface_mesh_simplification).
// CGAL's Garland-Heckbert quadrics live in a dynamic property map whose default value is an uninitialized
// Eigen 4x4 matrix, copied into every vertex before it is computed: GCC warns about the copy (a false positive;
// the pragma must precede the first Eigen header to reach it).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "foliate/leaves/simplify.hpp"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Surface_mesh_simplification/Edge_collapse_visitor_base.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <algorithm>
#include <limits>
#include <memory>
#include <optional>
#include <utility>

#include "foliate/core/errors.hpp"
#include "foliate/mesh/cgal_bridge.hpp"
#include "foliate/mesh/detail/self_intersections.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/metrics/distance.hpp"
#include "foliate/metrics/nesting.hpp"

namespace foliate {
namespace {

namespace SMS = CGAL::Surface_mesh_simplification;
using K = CgalKernel;
using Mesh = CgalMesh;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_face_graph_triangle_primitive<Mesh>>>;

/// Below 1/2, two bounded leaves cannot meet: a common point p would be within f times the clearance of the
/// closest points a and b on both leaves, so |a - b| <= f (d(a, leaf b) + d(b, leaf a)) <= 2 f |a - b|. Between
/// the samples the triangles stray up to 1.2 times as far (measured on nested spheres), hence 0.4.
constexpr double kClearanceFraction = 0.4;

/// Samples of a new triangle: the barycentric grid of this order (15 points, 10 off the opposite edge).
constexpr int kSampleOrder = 4;

/// Interrupt polls per collapse candidate: one in this many (a candidate costs microseconds).
constexpr int kPollEvery = 1024;

// The fallback levels of a leaf, in the order a crossing pair raises them.
enum Level { kFree = 0, kBounded = 1, kKept = 2 };

const char* mode_name(Level level) {
  switch (level) {
    case kFree: return "free";
    case kBounded: return "bounded";
    case kKept: return "kept";
  }
  return "kept";
}

K::Point_3 point(const Vec3& p) { return K::Point_3(p.x(), p.y(), p.z()); }

/// The unsimplified leaf with its AABB tree and, per face, how far a decimated triangle may stray from it; the
/// unsimplified neighbours, which no decimated triangle may meet.
/// The meshes are held by pointer: a tree refers to its mesh, which must not move.
struct Envelope {
  std::unique_ptr<Mesh> mesh;
  std::unique_ptr<Tree> tree;
  std::vector<double> tolerance;  ///< per face: kClearanceFraction times the smallest clearance of its vertices
  std::vector<std::unique_ptr<Mesh>> neighbours;
  std::vector<std::unique_ptr<Tree>> neighbour_trees;
};

std::unique_ptr<Tree> make_tree(const Mesh& mesh) {
  auto tree = std::make_unique<Tree>(faces(mesh).first, faces(mesh).second, mesh);
  tree->accelerate_distance_queries();
  return tree;
}

/// The envelope of `leaf` between its unsimplified neighbours (one or two). A vertex's clearance is its distance
/// to the neighbours and to the leaf's own sheets across it (the nearest hit of the rays along its normal, both
/// ways): two sheets of one leaf nearly touch between fingers or across a thin part, and their decimations
/// would cross.
Envelope make_envelope(const SurfaceMesh& leaf, const std::vector<const SurfaceMesh*>& neighbours,
                       Interrupter& interrupter) {
  Envelope e;
  e.mesh = std::make_unique<Mesh>(to_cgal_mesh(leaf, "leaf simplification"));
  e.tree = make_tree(*e.mesh);
  std::vector<double> clearance(leaf.vertices.size(), std::numeric_limits<double>::infinity());
  for (const SurfaceMesh* n : neighbours) {
    e.neighbours.push_back(std::make_unique<Mesh>(to_cgal_mesh(*n, "leaf simplification")));
    e.neighbour_trees.push_back(make_tree(*e.neighbours.back()));
    for (std::size_t v = 0; v < leaf.vertices.size(); ++v) {
      if (v % 4096 == 0) check_interrupt(interrupter, "leaf simplification");
      const double d = std::sqrt(e.neighbour_trees.back()->squared_distance(point(leaf.vertices[v])));
      clearance[v] = std::min(clearance[v], d);
    }
  }
  const std::vector<Vec3> normal = vertex_normals(leaf);
  const Mesh& mesh = *e.mesh;
  for (const Mesh::Vertex_index v : vertices(mesh)) {
    if (v.idx() % 4096 == 0) check_interrupt(interrupter, "leaf simplification");
    const Vec3& n = normal[v.idx()];
    if (!n.allFinite() || n.squaredNorm() == 0) continue;
    const K::Point_3 p = point(leaf.vertices[v.idx()]);
    auto incident = [&](const Mesh::Face_index f) {
      for (const Mesh::Vertex_index w : vertices_around_face(mesh.halfedge(f), mesh)) {
        if (w == v) return true;
      }
      return false;
    };
    for (const double sign : {1.0, -1.0}) {
      const K::Ray_3 ray(p, K::Vector_3(sign * n.x(), sign * n.y(), sign * n.z()));
      const auto hit = e.tree->first_intersection(ray, incident);
      if (!hit) continue;
      if (const K::Point_3* q = boost::get<K::Point_3>(&hit->first)) {
        clearance[v.idx()] = std::min(clearance[v.idx()], std::sqrt(CGAL::squared_distance(p, *q)));
      }
    }
  }
  e.tolerance.resize(leaf.faces.size());
  for (std::size_t f = 0; f < leaf.faces.size(); ++f) {
    const Face& t = leaf.faces[f];
    e.tolerance[f] = kClearanceFraction * std::min({clearance[t[0]], clearance[t[1]], clearance[t[2]]});
  }
  return e;
}

/// Rejects a collapse when a sample of a new triangle lies farther from the unsimplified leaf than the
/// tolerance of its closest face. The samples are the barycentric grid points with a weight on the placed
/// vertex: the edge opposite it is an edge of the current mesh, checked when it was made.
struct BoundedFilter {
  const Envelope* envelope;

  template <class Profile>
  boost::optional<typename Profile::Point> operator()(const Profile& profile,
                                                      boost::optional<typename Profile::Point> placed) const {
    if (!placed) return placed;
    const auto& vpm = profile.vertex_point_map();
    const auto& triangles = profile.triangles();
    // The first triangles are the ones incident to the edge (they vanish); in the others, v1 is the placed vertex.
    auto it = triangles.begin();
    if (profile.left_face_exists()) ++it;
    if (profile.right_face_exists()) ++it;
    for (; it != triangles.end(); ++it) {
      const K::Point_3& q = get(vpm, it->v0);
      const K::Point_3& r = get(vpm, it->v2);
      for (int i = 1; i <= kSampleOrder; ++i) {
        for (int j = 0; i + j <= kSampleOrder; ++j) {
          const double a = double(i) / kSampleOrder, b = double(j) / kSampleOrder, c = 1.0 - a - b;
          const K::Point_3 s(a * placed->x() + b * q.x() + c * r.x(), a * placed->y() + b * q.y() + c * r.y(),
                             a * placed->z() + b * q.z() + c * r.z());
          const auto [closest, face] = envelope->tree->closest_point_and_primitive(s);
          if (CGAL::squared_distance(s, closest) > CGAL::square(envelope->tolerance[face.idx()])) return boost::none;
        }
      }
      const K::Triangle_3 t(*placed, q, r);
      for (const auto& tree : envelope->neighbour_trees) {
        if (tree->do_intersect(t)) return boost::none;
      }
    }
    return placed;
  }
};

/// Polls the interrupter while the edge collapse runs (it has no other hook).
struct InterruptVisitor : SMS::Edge_collapse_visitor_base<Mesh> {
  Interrupter* interrupter;
  std::size_t target_edges;
  int* polls;

  template <class Profile>
  void OnSelected(const Profile&, boost::optional<double>, std::size_t initial, std::size_t current) {
    if (++*polls % kPollEvery != 0) return;
    const double done = initial > target_edges ? double(initial - current) / double(initial - target_edges) : 1.0;
    check_interrupt(*interrupter, "leaf simplification", int(100 * std::clamp(done, 0.0, 1.0)));
  }
};

/// `leaf` decimated to about `target_faces` faces; with `envelope`, every collapse stays within it.
SurfaceMesh decimate(const SurfaceMesh& leaf, int target_faces, const Envelope* envelope, Interrupter& interrupter) {
  Mesh mesh = to_cgal_mesh(leaf, "leaf simplification");
  // A closed triangle mesh has 3F/2 edges, and a collapse removes 3 edges: stopping below 3N/2 + 2 edges leaves
  // N faces, or N +- 1 for an odd N (the face count of a closed mesh is even).
  const std::size_t target_edges = 3 * std::size_t(target_faces) / 2 + 2;
  SMS::Count_stop_predicate<Mesh> stop(target_edges);
  SMS::GarlandHeckbert_plane_policies<Mesh, K> quadrics(mesh);
  int polls = 0;
  InterruptVisitor visitor;
  visitor.interrupter = &interrupter;
  visitor.target_edges = target_edges;
  visitor.polls = &polls;
  auto np = CGAL::parameters::get_cost(quadrics.get_cost()).get_placement(quadrics.get_placement()).visitor(visitor);
  if (envelope) {
    SMS::edge_collapse(mesh, stop, np.filter(BoundedFilter{envelope}));
  } else {
    SMS::edge_collapse(mesh, stop, np);
  }
  mesh.collect_garbage();
  return from_cgal_mesh(mesh, "leaf simplification");
}

}  // namespace

void check_options(const SimplifyOptions& options) {
  if (options.target_faces < 0) throw UsageError("leaf faces must be at least 0 (0 keeps every face)");
  if (options.target_faces > 0 && options.target_faces < 4) {
    throw UsageError("leaf faces must be 0 (keep every face) or at least 4 (a tetrahedron)");
  }
  if (options.distance_samples < 1) throw UsageError("leaf simplification: distance samples must be at least 1");
}

std::vector<LeafSimplification> simplify_leaves(std::vector<SurfaceMesh>& leaves, const SimplifyOptions& options,
                                                Interrupter& interrupter) {
  check_options(options);
  const std::size_t n = leaves.size();
  std::vector<LeafSimplification> out(n);
  for (std::size_t k = 0; k < n; ++k) out[k].faces_before = out[k].faces_after = int(leaves[k].faces.size());
  if (options.target_faces == 0 || n == 0) return out;
  const std::vector<SurfaceMesh> original = leaves;
  const double diagonal = bounding_box(original.front()).diagonal();

  // A leaf at or under the budget is kept from the start; the others start free.
  std::vector<Level> level(n, kKept);
  std::vector<char> redo(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    if (out[k].faces_before > options.target_faces) level[k] = kFree, redo[k] = 1;
  }
  // Lazily: whether the unsimplified pair (k, k + 1) nests.
  std::vector<std::optional<bool>> pair_nested(n);
  auto originally_nested = [&](std::size_t k) {
    if (!pair_nested[k]) pair_nested[k] = check_nesting(original[k], original[k + 1], kEveryVertex).nested();
    return *pair_nested[k];
  };

  for (;;) {
    // redo: the leaves whose level rose (or the free ones, at first); only their pairs are checked again.
    const std::vector<char> fresh = std::exchange(redo, std::vector<char>(n, 0));
    if (std::none_of(fresh.begin(), fresh.end(), [](char c) { return c != 0; })) break;
    for (std::size_t k = 0; k < n; ++k) {
      if (!fresh[k]) continue;
      if (level[k] == kKept) {
        leaves[k] = original[k];
      } else if (level[k] == kFree) {
        leaves[k] = decimate(original[k], options.target_faces, nullptr, interrupter);
      } else {
        std::vector<const SurfaceMesh*> neighbours;
        if (k > 0) neighbours.push_back(&original[k - 1]);
        if (k + 1 < n) neighbours.push_back(&original[k + 1]);
        const Envelope envelope = make_envelope(original[k], neighbours, interrupter);
        leaves[k] = decimate(original[k], options.target_faces, &envelope, interrupter);
      }
      out[k].faces_after = int(leaves[k].faces.size());
    }
    // A pair that crosses, where the unsimplified pair nested, raises its lower leaf, or both when they are at the
    // same level. One level per round, from the levels the round checked.
    std::vector<char> rise(n, 0);
    for (std::size_t k = 0; k + 1 < n; ++k) {
      check_interrupt(interrupter, "leaf simplification");
      if (!(fresh[k] || fresh[k + 1]) || (level[k] == kKept && level[k + 1] == kKept)) continue;
      if (check_nesting(leaves[k], leaves[k + 1], kEveryVertex).nested() || !originally_nested(k)) continue;
      if (level[k] <= level[k + 1]) rise[k] = 1;
      if (level[k + 1] <= level[k]) rise[k + 1] = 1;
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (rise[k] && level[k] != kKept) level[k] = Level(level[k] + 1), redo[k] = 1;
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (out[k].faces_before <= options.target_faces) continue;  // mode "none"
    check_interrupt(interrupter, "leaf simplification");
    out[k].mode = mode_name(level[k]);
    if (level[k] != kKept) {
      DistanceOptions d;
      d.samples = options.distance_samples;
      out[k].deviation = surface_distance(leaves[k], original[k], d).hausdorff / diagonal;
      out[k].self_intersections = int(detail::find_self_intersections(leaves[k]).pairs);
    }
  }
  return out;
}

}  // namespace foliate
