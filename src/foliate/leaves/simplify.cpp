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
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numeric>
#include <array>
#include <unordered_map>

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
using Point = K::Point_3;
using Triangle = K::Triangle_3;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_face_graph_triangle_primitive<Mesh>>>;
using VertexIndex = Mesh::Vertex_index;
using FaceIndex = Mesh::Face_index;

/// Interrupt polls per collapse candidate: one in this many (a candidate costs microseconds).
constexpr int kPollEvery = 1024;

/// The grid's cell, relative to the leaf's current edge length (the grid is rebuilt each time the face count
/// halves): a few faces a cell, and a new triangle within a few cells.
constexpr double kCellPerEdge = 1.0;

/// A closed surface of the decimated leaf's pair, static while the leaf is decimated, with one vertex of each
/// of its components: a collapse must not meet the surface, nor enclose a whole component between the faces it
/// removes and the ones it makes.
struct Neighbour {
  std::unique_ptr<Mesh> mesh;  // held by pointer: the tree refers to it
  std::unique_ptr<Tree> tree;
  std::vector<Point> pieces;
};

/// Vertex-connected components of `mesh`: the component of each vertex.
std::vector<int> components(const std::vector<Vec3>& vertices, const std::vector<Face>& faces, int& count) {
  std::vector<int> parent(vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const Face& f : faces) {
    for (int i = 1; i < 3; ++i) parent[find(f[i])] = find(f[0]);
  }
  std::vector<int> id(vertices.size(), -1), component(vertices.size());
  count = 0;
  for (std::size_t v = 0; v < vertices.size(); ++v) {
    int& c = id[find(int(v))];
    if (c < 0) c = count++;
    component[v] = c;
  }
  return component;
}

Point point(const Vec3& p) { return Point(p.x(), p.y(), p.z()); }

Neighbour make_neighbour(const SurfaceMesh& leaf) {
  Neighbour n;
  n.mesh = std::make_unique<Mesh>(to_cgal_mesh(leaf, "leaf simplification"));
  n.tree = std::make_unique<Tree>(faces(*n.mesh).first, faces(*n.mesh).second, *n.mesh);
  int count = 0;
  const std::vector<int> component = components(leaf.vertices, leaf.faces, count);
  n.pieces.resize(count);
  std::vector<char> seen(count, 0);
  for (std::size_t v = 0; v < leaf.vertices.size(); ++v) {
    if (!seen[component[v]]) seen[component[v]] = 1, n.pieces[component[v]] = point(leaf.vertices[v]);
  }
  return n;
}

/// The solid angle of triangle (a, b, c) seen from x, signed by its orientation (Van Oosterom and Strackee).
double solid_angle(const Point& x, const Point& a, const Point& b, const Point& c) {
  const K::Vector_3 u = a - x, v = b - x, w = c - x;
  const double lu = std::sqrt(u.squared_length()), lv = std::sqrt(v.squared_length()),
               lw = std::sqrt(w.squared_length());
  const double det = CGAL::determinant(u, v, w);
  const double den = lu * lv * lw + (u * v) * lw + (v * w) * lu + (w * u) * lv;
  return 2.0 * std::atan2(det, den);
}

/// The faces of the mesh being decimated, bucketed by the cells of a uniform grid that their bounding boxes
/// cover. Entries go stale when a face moves or is removed; a query tests the current faces, so stale entries
/// cost a test, not a wrong answer.
class FaceGrid {
 public:
  FaceGrid(const Mesh& mesh, double cell)
      : mesh_(mesh), cell_(cell), stamp_(mesh.number_of_faces() + mesh.number_of_removed_faces(), 0) {
    for (const FaceIndex f : faces(mesh)) insert(f);
  }

  void insert(FaceIndex f) {
    for_cells(box(f), [&](std::uint64_t key) { cells_[key].push_back(f); });
  }

  /// Calls `visit(f)` once for every live face whose bounding box overlaps `b`.
  template <class Visit>
  void query(const CGAL::Bbox_3& b, Visit&& visit) {
    ++query_;
    for_cells(b, [&](std::uint64_t key) {
      const auto it = cells_.find(key);
      if (it == cells_.end()) return;
      for (const FaceIndex f : it->second) {
        if (stamp_[f.idx()] == query_ || mesh_.is_removed(f)) continue;
        stamp_[f.idx()] = query_;
        if (CGAL::do_overlap(box(f), b)) visit(f);
      }
    });
  }

  /// The corners of face `f`, in the order of vertices_around_face.
  std::array<VertexIndex, 3> corners(FaceIndex f) const {
    const auto h = mesh_.halfedge(f);
    return {mesh_.target(h), mesh_.target(mesh_.next(h)), mesh_.source(h)};
  }

  Triangle triangle(FaceIndex f) const {
    const std::array<VertexIndex, 3> c = corners(f);
    return Triangle(mesh_.point(c[0]), mesh_.point(c[1]), mesh_.point(c[2]));
  }

 private:
  CGAL::Bbox_3 box(FaceIndex f) const { return triangle(f).bbox(); }

  template <class Cell>
  void for_cells(const CGAL::Bbox_3& b, Cell&& cell) const {
    const auto lo = [&](double v) { return std::int64_t(std::floor(v / cell_)); };
    for (std::int64_t i = lo(b.xmin()); i <= lo(b.xmax()); ++i) {
      for (std::int64_t j = lo(b.ymin()); j <= lo(b.ymax()); ++j) {
        for (std::int64_t k = lo(b.zmin()); k <= lo(b.zmax()); ++k) {
          // 21 bits per axis: a leaf spans far fewer cells, so distinct cells get distinct keys (a collision
          // would only add candidates).
          cell((std::uint64_t(i) & 0x1fffff) | (std::uint64_t(j) & 0x1fffff) << 21 |
               (std::uint64_t(k) & 0x1fffff) << 42);
        }
      }
    }
  }

  const Mesh& mesh_;
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<FaceIndex>> cells_;
  std::vector<std::uint64_t> stamp_;
  std::uint64_t query_ = 0;
};

/// What the filter and the visitor share while one leaf is decimated.
struct Decimation {
  const Mesh* mesh = nullptr;
  std::unique_ptr<FaceGrid> grid;  ///< none: a free decimation
  double area = 0;                 ///< the leaf's, which the collapses barely change
  std::size_t grid_faces = 0;      ///< faces when the grid was built

  void renew_grid() {
    grid_faces = mesh->number_of_faces();
    // An equilateral triangle of area A has edges sqrt(4 A / sqrt(3)).
    const double edge = std::sqrt(4.0 * area / (std::sqrt(3.0) * double(grid_faces)));
    grid = std::make_unique<FaceGrid>(*mesh, kCellPerEdge * edge);
  }
  std::vector<const Neighbour*> neighbours;
  std::vector<int> component;      ///< per vertex of the mesh
  std::vector<VertexIndex> piece;  ///< a live vertex of each component
  std::vector<Triangle> made, removed;  ///< the filter's scratch: a collapse's new and removed triangles
  std::vector<std::array<VertexIndex, 2>> made_link;
  Interrupter* interrupter = nullptr;
  std::size_t target_edges = 0;
  int polls = 0;
};

/// Two triangles that share exactly the vertex at corner `i` of `a` and corner `j` of `b` meet elsewhere iff
/// the edge of one opposite that vertex meets the other.
bool meet_beyond_vertex(const Triangle& a, int i, const Triangle& b, int j) {
  const K::Segment_3 ea(a[(i + 1) % 3], a[(i + 2) % 3]), eb(b[(j + 1) % 3], b[(j + 2) % 3]);
  return CGAL::do_intersect(ea, b) || CGAL::do_intersect(eb, a);
}

/// Accepts a collapse only if its new triangles meet neither the leaf's other faces nor its neighbours, and
/// if no component of the leaf or of a neighbour lies between the faces it removes and the ones it makes (a
/// component there would change sides without any face meeting it). CGAL's own test has already refused
/// collapses that fold a new triangle onto its neighbour across the link.
struct ConstrainedFilter {
  Decimation* d;

  template <class Profile>
  boost::optional<typename Profile::Point> operator()(const Profile& profile,
                                                      boost::optional<typename Profile::Point> placed) const {
    if (!placed) return placed;
    const Mesh& mesh = *d->mesh;
    const VertexIndex v0 = profile.v0(), v1 = profile.v1();
    // The profile's first triangles are the ones on the edge (they vanish); in the others the middle corner is
    // v0 or v1, which the placed vertex replaces. Corners are in the mesh's orientation.
    const auto& triangles = profile.triangles();
    const std::size_t vanishing = std::size_t(profile.left_face_exists()) + std::size_t(profile.right_face_exists());
    std::vector<Triangle>& made = d->made;
    std::vector<std::array<VertexIndex, 2>>& made_link = d->made_link;
    std::vector<Triangle>& removed = d->removed;
    made.clear(), made_link.clear(), removed.clear();
    CGAL::Bbox_3 box = placed->bbox();
    for (std::size_t t = 0; t < triangles.size(); ++t) {
      const auto& tr = triangles[t];
      const Point &a = mesh.point(tr.v0), &b = mesh.point(tr.v1), &c = mesh.point(tr.v2);
      removed.emplace_back(a, b, c);
      box += removed.back().bbox();
      if (t < vanishing) continue;
      made.emplace_back(a, *placed, c);
      made_link.push_back({tr.v0, tr.v2});
    }
    // The new triangles among themselves: neighbours around the placed vertex share an edge (CGAL checked
    // their fold); the others share only the placed vertex.
    for (std::size_t i = 0; i < made.size(); ++i) {
      for (std::size_t j = i + 1; j < made.size(); ++j) {
        const bool adjacent = made_link[i][0] == made_link[j][1] || made_link[i][1] == made_link[j][0];
        if (!adjacent && meet_beyond_vertex(made[i], 1, made[j], 1)) return boost::none;
      }
    }
    // Against the leaf's other faces, from the grid.
    bool meets = false;
    for (std::size_t i = 0; i < made.size() && !meets; ++i) {
      d->grid->query(made[i].bbox(), [&](FaceIndex f) {
        if (meets) return;
        const std::array<VertexIndex, 3> corner = d->grid->corners(f);
        int shared_made = -1, shared_face = -1, shared = 0;
        for (int c = 0; c < 3; ++c) {
          if (corner[c] == v0 || corner[c] == v1) return;  // a face of the patch: it vanishes
          if (corner[c] == made_link[i][0]) shared_made = 0, shared_face = c, ++shared;
          if (corner[c] == made_link[i][1]) shared_made = 2, shared_face = c, ++shared;
        }
        if (shared >= 2) return;  // the face across the link edge: CGAL checked the fold
        const Triangle other = d->grid->triangle(f);
        meets = shared == 0 ? CGAL::do_intersect(made[i], other)
                            : meet_beyond_vertex(made[i], shared_made, other, shared_face);
      });
    }
    if (meets) return boost::none;
    for (const Neighbour* n : d->neighbours) {
      for (const Triangle& t : made) {
        if (n->tree->do_intersect(t)) return boost::none;
      }
    }
    // A component inside the closed surface of the removed faces and the new ones, reversed.
    auto enclosed = [&](const Point& x) {
      if (!CGAL::do_overlap(box, x.bbox())) return false;
      double w = 0;
      for (const Triangle& t : removed) w += solid_angle(x, t[0], t[1], t[2]);
      for (const Triangle& t : made) w -= solid_angle(x, t[0], t[1], t[2]);
      return std::abs(w) > 2 * CGAL_PI;  // a winding number above one half
    };
    for (const Neighbour* n : d->neighbours) {
      for (const Point& x : n->pieces) {
        if (enclosed(x)) return boost::none;
      }
    }
    const int own = d->component[v0.idx()];
    for (std::size_t c = 0; c < d->piece.size(); ++c) {
      if (int(c) != own && enclosed(mesh.point(d->piece[c]))) return boost::none;
    }
    return placed;
  }
};

/// Keeps the grid and the components' vertices current, and polls the interrupter (the edge collapse has no
/// other hook).
struct Visitor : SMS::Edge_collapse_visitor_base<Mesh> {
  Decimation* d;

  // Collecting the edges and their costs takes about a second on a large leaf.
  template <class Profile>
  void OnCollected(const Profile&, const boost::optional<double>&) {
    if (++d->polls % kPollEvery == 0) check_interrupt(*d->interrupter, "leaf simplification", 0);
  }

  template <class Profile>
  void OnSelected(const Profile&, boost::optional<double>, std::size_t initial, std::size_t current) {
    if (++d->polls % kPollEvery != 0) return;
    const double done =
        initial > d->target_edges ? double(initial - current) / double(initial - d->target_edges) : 1.0;
    check_interrupt(*d->interrupter, "leaf simplification", int(100 * std::clamp(done, 0.0, 1.0)));
  }

  template <class Profile>
  void OnCollapsed(const Profile& profile, VertexIndex kept) {
    if (!d->grid) return;
    const Mesh& mesh = *d->mesh;
    if (2 * mesh.number_of_faces() < d->grid_faces) {
      d->renew_grid();
    } else {
      for (const FaceIndex f : faces_around_target(mesh.halfedge(kept), mesh)) {
        if (f != Mesh::null_face()) d->grid->insert(f);
      }
    }
    VertexIndex& piece = d->piece[d->component[kept.idx()]];
    if (piece == profile.v0() || piece == profile.v1()) piece = kept;
  }
};

/// Stops at the edge count, or at the first collapse that costs more than `max_cost`; records the largest
/// cost of the collapses it let through.
struct Stop {
  std::size_t edges;
  double max_cost;
  double* reached;

  template <class Profile>
  bool operator()(const double& cost, const Profile&, std::size_t, std::size_t current) const {
    if (current < edges || cost > max_cost) return true;
    *reached = std::max(*reached, cost);
    return false;
  }
};

/// Decimates `mesh` in place towards `d.target_edges` edges, stopping at collapses that cost more than
/// `max_cost`; with `d.grid`, under ConstrainedFilter. Returns the largest cost it collapsed at.
double collapse(Mesh& mesh, double max_cost, Decimation& d) {
  double reached = 0;
  const Stop stop{d.target_edges, max_cost, &reached};
  SMS::GarlandHeckbert_plane_policies<Mesh, K> quadrics(mesh);
  Visitor visitor;
  visitor.d = &d;
  const auto np =
      CGAL::parameters::get_cost(quadrics.get_cost()).get_placement(quadrics.get_placement()).visitor(visitor);
  if (d.grid) {
    SMS::edge_collapse(mesh, stop, np.filter(ConstrainedFilter{&d}));
  } else {
    SMS::edge_collapse(mesh, stop, np);
  }
  return reached;
}

/// `leaf` decimated to about `target_faces` faces, constrained as ConstrainedFilter says by `neighbours`, and
/// no further than a free decimation to `target_faces` goes: where the constraints refuse collapses the leaf
/// keeps more faces, instead of the free regions being coarsened past the budget's level of detail to make up
/// the count (which cut off whole fingers of level-set leaves, 0.03 of the diagonal).
SurfaceMesh decimate(const SurfaceMesh& leaf, int target_faces, const std::vector<const Neighbour*>& neighbours,
                     Interrupter& interrupter) {
  Decimation d;
  d.interrupter = &interrupter;
  // A closed triangle mesh has 3F/2 edges, and a collapse removes 3 edges: stopping below 3N/2 + 2 edges leaves
  // N faces, or N +- 1 for an odd N (the face count of a closed mesh is even).
  d.target_edges = 3 * std::size_t(target_faces) / 2 + 2;
  Mesh mesh = to_cgal_mesh(leaf, "leaf simplification");
  double level = 0;
  {
    Mesh trial = mesh;
    d.mesh = &trial;
    level = collapse(trial, std::numeric_limits<double>::infinity(), d);
  }
  check_interrupt(interrupter, "leaf simplification");
  d.mesh = &mesh;
  d.area = surface_area(leaf);
  d.renew_grid();
  d.neighbours = neighbours;
  int count = 0;
  d.component = components(leaf.vertices, leaf.faces, count);
  d.piece.assign(count, Mesh::null_vertex());
  for (const VertexIndex v : vertices(mesh)) {
    if (d.piece[d.component[v.idx()]] == Mesh::null_vertex()) d.piece[d.component[v.idx()]] = v;
  }
  collapse(mesh, level, d);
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
  const double diagonal = bounding_box(leaves.front()).diagonal();

  // Outermost first: leaf k is decimated between the written leaf k - 1 and the unsimplified leaf k + 1, so
  // the pairs it starts from nest when the unsimplified pairs do.
  for (std::size_t k = 0; k < n; ++k) {
    if (out[k].faces_before <= options.target_faces) continue;  // mode "none"
    check_interrupt(interrupter, "leaf simplification");
    std::vector<Neighbour> neighbours;
    if (k > 0) neighbours.push_back(make_neighbour(leaves[k - 1]));
    if (k + 1 < n) neighbours.push_back(make_neighbour(leaves[k + 1]));
    std::vector<const Neighbour*> pointers;
    for (const Neighbour& nb : neighbours) pointers.push_back(&nb);
    SurfaceMesh decimated = decimate(leaves[k], options.target_faces, pointers, interrupter);
    // The filter makes the pairs nest by construction. The check is the safety net (exact surface test, the
    // default 2000 sampled vertices inside; every vertex would take seconds per leaf): a pair that nested
    // before and crosses now has its leaf written unsimplified.
    check_interrupt(interrupter, "leaf simplification");
    const bool outer_ok = k == 0 || check_nesting(leaves[k - 1], decimated).nested() ||
                          !check_nesting(leaves[k - 1], leaves[k]).nested();
    const bool inner_ok = k + 1 == n || check_nesting(decimated, leaves[k + 1]).nested() ||
                          !check_nesting(leaves[k], leaves[k + 1]).nested();
    if (!(outer_ok && inner_ok)) {
      out[k].mode = "kept";
      continue;
    }
    out[k].mode = "decimated";
    DistanceOptions o;
    o.samples = options.distance_samples;
    out[k].deviation = surface_distance(decimated, leaves[k], o).hausdorff / diagonal;
    out[k].self_intersections = int(detail::find_self_intersections(decimated).pairs);
    out[k].faces_after = int(decimated.faces.size());
    leaves[k] = std::move(decimated);
  }
  return out;
}

}  // namespace foliate
