#include "foliate/metrics/nesting.hpp"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/intersection.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>

#include "foliate/core/errors.hpp"

namespace foliate {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;

Mesh to_cgal(const SurfaceMesh& m) {
  Mesh out;
  std::vector<Mesh::Vertex_index> v;
  v.reserve(m.vertices.size());
  for (const Vec3& p : m.vertices) v.push_back(out.add_vertex(K::Point_3(p.x(), p.y(), p.z())));
  for (const Face& f : m.faces) {
    if (out.add_face(v[f[0]], v[f[1]], v[f[2]]) == Mesh::null_face()) {
      throw InvalidInput("nesting check: a leaf is not a manifold surface");
    }
  }
  return out;
}

}  // namespace

NestingCheck check_nesting(const SurfaceMesh& outer, const SurfaceMesh& inner, int max_samples) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  const Mesh a = to_cgal(outer), b = to_cgal(inner);
  NestingCheck result;
  // Surfaces only: containment is tested below with the exact side-of-mesh predicate.
  result.surfaces_intersect = PMP::do_intersect(a, b, CGAL::parameters::do_overlap_test_of_bounded_sides(false),
                                                CGAL::parameters::do_overlap_test_of_bounded_sides(false));
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;
  const Tree tree(faces(a).first, faces(a).second, a);
  CGAL::Side_of_triangle_mesh<Mesh, K> side(tree);
  const std::size_t n = inner.vertices.size();
  const std::size_t stride = std::max<std::size_t>(1, n / std::max(1, max_samples));
  for (std::size_t i = 0; i < n; i += stride) {
    const K::Point_3 p(inner.vertices[i].x(), inner.vertices[i].y(), inner.vertices[i].z());
    if (side(p) != CGAL::ON_BOUNDED_SIDE) {
      result.inner_inside = false;
      ++result.outside_samples;
      result.outside_depth = std::max(result.outside_depth, std::sqrt(tree.squared_distance(p)));
    }
  }
  return result;
}

NestingDefects nesting_defects(const SurfaceMesh& outer, const SurfaceMesh& inner) {
  const Mesh a = to_cgal(outer);
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;
  const Tree tree(faces(a).first, faces(a).second, a);
  CGAL::Side_of_triangle_mesh<Mesh, K> side(tree);
  const auto point = [&](int v) {
    const Vec3& p = inner.vertices[v];
    return K::Point_3(p.x(), p.y(), p.z());
  };
  NestingDefects d;
  for (int v = 0; v < int(inner.vertices.size()); ++v) {
    if (side(point(v)) != CGAL::ON_BOUNDED_SIDE) d.outside_vertices.push_back(v);
  }
  for (int f = 0; f < int(inner.faces.size()); ++f) {
    const Face& t = inner.faces[f];
    if (tree.do_intersect(K::Triangle_3(point(t[0]), point(t[1]), point(t[2])))) d.crossing_faces.push_back(f);
  }
  return d;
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
