#include "foliate/metrics/distance.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <cmath>

#include "foliate/mesh/measures.hpp"

namespace foliate {
namespace {

using K = CGAL::Simple_cartesian<double>;
using Triangles = std::vector<K::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

K::Point_3 cg(const Vec3& p) { return K::Point_3(p.x(), p.y(), p.z()); }

Triangles triangles(const SurfaceMesh& m) {
  Triangles t;
  t.reserve(m.faces.size());
  for (const Face& f : m.faces) t.emplace_back(cg(m.vertices[f[0]]), cg(m.vertices[f[1]]), cg(m.vertices[f[2]]));
  return t;
}

struct Directed {
  double max = 0.0, mean = 0.0;
};

// Samples `from` with a deterministic stratified pattern per face (count proportional to area, at least
// the face's centroid) plus its vertices, and measures exact distances to the surface in `tree`.
Directed directed_distance(const SurfaceMesh& from, const Tree& tree, int samples, Interrupter* interrupter) {
  const double area = surface_area(from);
  Directed d;
  if (area <= 0) return d;
  double weighted = 0.0, weight = 0.0;
  std::size_t polled = 0;
  auto poll = [&] {
    if (interrupter && ++polled % 4096 == 0) check_interrupt(*interrupter, "surface distance");
  };
  for (const Face& f : from.faces) {
    poll();
    const Vec3 &a = from.vertices[f[0]], &b = from.vertices[f[1]], &c = from.vertices[f[2]];
    const double fa = 0.5 * (b - a).cross(c - a).norm();
    // k x k barycentric grid points in the triangle, k from the face's share of the samples.
    const int k = std::max(1, int(std::ceil(std::sqrt(2.0 * samples * fa / area))));
    const int count = k * (k + 1) / 2;
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j < k - i; ++j) {
        const double u = (i + 1.0 / 3.0) / k, v = (j + 1.0 / 3.0) / k;
        const Vec3 p = a + u * (b - a) + v * (c - a);
        const double dist = std::sqrt(tree.squared_distance(cg(p)));
        d.max = std::max(d.max, dist);
        weighted += dist * fa / count;
      }
    }
    weight += fa;
  }
  for (const Vec3& v : from.vertices) {
    poll();
    d.max = std::max(d.max, std::sqrt(tree.squared_distance(cg(v))));
  }
  d.mean = weighted / weight;
  return d;
}

}  // namespace

SurfaceDistance surface_distance(const SurfaceMesh& a, const SurfaceMesh& b, const DistanceOptions& options) {
  const Triangles ta = triangles(a), tb = triangles(b);
  Tree tree_a(ta.begin(), ta.end()), tree_b(tb.begin(), tb.end());
  tree_a.accelerate_distance_queries();
  tree_b.accelerate_distance_queries();
  const Directed ab = directed_distance(a, tree_b, options.samples, options.interrupter);
  const Directed ba = directed_distance(b, tree_a, options.samples, options.interrupter);
  return SurfaceDistance{std::max(ab.max, ba.max), 0.5 * (ab.mean + ba.mean)};
}

}  // namespace foliate
