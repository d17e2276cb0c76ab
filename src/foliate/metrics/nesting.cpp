#include "foliate/metrics/nesting.hpp"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <cmath>

#include "foliate/core/errors.hpp"
#include "foliate/mesh/cgal_bridge.hpp"

namespace foliate {
namespace {

using K = CgalKernel;
using Mesh = CgalMesh;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_face_graph_triangle_primitive<Mesh>>>;

K::Point_3 point(const Vec3& p) { return K::Point_3(p.x(), p.y(), p.z()); }

K::Triangle_3 triangle(const SurfaceMesh& m, int f) {
  const Face& t = m.faces[f];
  return K::Triangle_3(point(m.vertices[t[0]]), point(m.vertices[t[1]]), point(m.vertices[t[2]]));
}

// Exact test whether two triangles share a point, either of them possibly degenerate. CGAL's triangle-triangle
// predicate requires non-degenerate triangles (a precondition, unchecked in release builds, where it answered
// both ways on the same pair), and projected same-triangulation leaves have zero-area triangles where
// vertices snapped onto one point of the leaf. A degenerate triangle is the union of its edges.
bool triangles_meet(const K::Triangle_3& a, const K::Triangle_3& b) {
  const bool da = a.is_degenerate(), db = b.is_degenerate();
  if (!da && !db) return CGAL::do_intersect(a, b);
  if (!da) return triangles_meet(b, a);
  for (int i = 0; i < 3; ++i) {
    const K::Point_3 &p = a.vertex(i), &q = a.vertex(i + 1);
    if (!db) {
      if (p == q ? b.has_on(p) : CGAL::do_intersect(K::Segment_3(p, q), b)) return true;
      continue;
    }
    for (int j = 0; j < 3; ++j) {
      const K::Point_3 &r = b.vertex(j), &t = b.vertex(j + 1);
      const bool meet = p == q   ? (r == t ? p == r : K::Segment_3(r, t).has_on(p))
                        : r == t ? K::Segment_3(p, q).has_on(r)
                                 : CGAL::do_intersect(K::Segment_3(p, q), K::Segment_3(r, t));
      if (meet) return true;
    }
  }
  return false;
}

// Faces of `inner` that meet a face of `outer` (box intersection, then the exact test).
std::vector<int> meeting_faces(const SurfaceMesh& outer, const SurfaceMesh& inner, Interrupter* interrupter) {
  using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, int, CGAL::Box_intersection_d::ID_FROM_BOX_ADDRESS>;
  const auto boxes = [](const SurfaceMesh& m) {
    std::vector<Box> b;
    b.reserve(m.faces.size());
    for (int f = 0; f < int(m.faces.size()); ++f) b.emplace_back(triangle(m, f).bbox(), f);
    return b;
  };
  const std::vector<Box> a = boxes(outer), b = boxes(inner);
  // Sorting pointers instead of the boxes themselves, as CGAL's own mesh intersection does.
  const auto pointers = [](const std::vector<Box>& boxes) {
    std::vector<const Box*> p;
    p.reserve(boxes.size());
    for (const Box& x : boxes) p.push_back(&x);
    return p;
  };
  std::vector<const Box*> pa = pointers(a), pb = pointers(b);
  std::vector<char> meets(inner.faces.size(), 0);
  std::size_t pairs = 0;
  CGAL::box_intersection_d(pa.begin(), pa.end(), pb.begin(), pb.end(), [&](const Box* x, const Box* y) {
    if (interrupter && ++pairs % 4096 == 0) check_interrupt(*interrupter, "nesting check");
    if (!meets[y->info()] && triangles_meet(triangle(outer, x->info()), triangle(inner, y->info()))) {
      meets[y->info()] = 1;
    }
  }, std::ptrdiff_t(2000));
  std::vector<int> out;
  for (int f = 0; f < int(meets.size()); ++f)
    if (meets[f]) out.push_back(f);
  return out;
}

}  // namespace

NestingCheck check_nesting(const SurfaceMesh& outer, const SurfaceMesh& inner, const NestingOptions& options) {
  const Mesh a = to_cgal_mesh(outer, "nesting check");
  NestingCheck result;
  // Surfaces only: containment is tested below with the exact side-of-mesh predicate.
  std::vector<int> crossing = meeting_faces(outer, inner, options.interrupter);
  result.surfaces_intersect = !crossing.empty();
  if (options.list_defects) result.crossing_faces = std::move(crossing);
  const Tree tree(faces(a).first, faces(a).second, a);
  CGAL::Side_of_triangle_mesh<Mesh, K> side(tree);
  const std::size_t n = inner.vertices.size();
  const std::size_t stride =
      options.max_samples > 0 ? std::max<std::size_t>(1, n / std::size_t(options.max_samples)) : 1;
  for (std::size_t i = 0, polled = 0; i < n; i += stride) {
    if (options.interrupter && ++polled % 4096 == 0) check_interrupt(*options.interrupter, "nesting check");
    const K::Point_3 p = point(inner.vertices[i]);
    if (side(p) != CGAL::ON_BOUNDED_SIDE) {
      result.inner_inside = false;
      ++result.outside_samples;
      result.outside_depth = std::max(result.outside_depth, std::sqrt(tree.squared_distance(p)));
      if (options.list_defects) result.outside_vertices.push_back(int(i));
    }
  }
  return result;
}

std::vector<NestingCheck> check_consecutive_nesting(const std::vector<SurfaceMesh>& outer_to_inner) {
  std::vector<NestingCheck> checks;
  for (std::size_t k = 0; k + 1 < outer_to_inner.size(); ++k) {
    checks.push_back(check_nesting(outer_to_inner[k], outer_to_inner[k + 1]));
  }
  return checks;
}

int nesting_violations(const std::vector<NestingCheck>& checks) {
  return int(std::count_if(checks.begin(), checks.end(), [](const NestingCheck& c) { return !c.nested(); }));
}

}  // namespace foliate
