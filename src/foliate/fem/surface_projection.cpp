// Closest-point projection onto the free surface (Section 2.6) and ray casts for the thin-part test, with CGAL AABB trees.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <Eigen/Dense>

#include <algorithm>
#include <iterator>

#include "foliate/fem/detail/surface_ops.hpp"

namespace foliate::detail {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Triangle = Kernel::Triangle_3;
using Iterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, Iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

Kernel::Point_3 point(const Vec3& p) { return {p.x(), p.y(), p.z()}; }

/// Barycentric coordinates of q (a point of the triangle) clamped to the triangle.
Vec3 barycentric(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& q) {
  Eigen::Matrix<double, 3, 2> m;
  m.col(0) = b - a;
  m.col(1) = c - a;
  const Eigen::Vector2d uv = m.colPivHouseholderQr().solve(q - a);
  Vec3 w(1.0 - uv[0] - uv[1], uv[0], uv[1]);
  w = w.cwiseMax(0.0);
  const double s = w.sum();
  return s > 0 ? Vec3(w / s) : Vec3(1.0 / 3, 1.0 / 3, 1.0 / 3);
}

}  // namespace

std::vector<SurfacePoint> project_onto(const SurfaceMesh& mesh, const std::vector<Vec3>& points) {
  std::vector<Triangle> triangles;
  triangles.reserve(mesh.faces.size());
  for (const Face& f : mesh.faces) {
    triangles.emplace_back(point(mesh.vertices[f[0]]), point(mesh.vertices[f[1]]), point(mesh.vertices[f[2]]));
  }
  Tree tree(triangles.begin(), triangles.end());
  tree.accelerate_distance_queries();
  std::vector<SurfacePoint> out(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto [closest, primitive] = tree.closest_point_and_primitive(point(points[i]));
    const int face = int(primitive - triangles.begin());
    const Face& f = mesh.faces[face];
    out[i].face = face;
    out[i].bary = barycentric(mesh.vertices[f[0]], mesh.vertices[f[1]], mesh.vertices[f[2]],
                              Vec3(closest.x(), closest.y(), closest.z()));
  }
  return out;
}

}  // namespace foliate::detail

namespace foliate::detail {

std::vector<char> thin_vertices(const SurfaceMesh& mesh, const std::vector<Vec3>& directions,
                                const std::vector<double>& reach) {
  using Segment = Kernel::Segment_3;
  std::vector<Triangle> triangles;
  triangles.reserve(mesh.faces.size());
  for (const Face& f : mesh.faces) {
    triangles.emplace_back(point(mesh.vertices[f[0]]), point(mesh.vertices[f[1]]), point(mesh.vertices[f[2]]));
  }
  const Tree tree(triangles.begin(), triangles.end());
  std::vector<std::vector<int>> incident(mesh.vertices.size());
  for (int f = 0; f < int(mesh.faces.size()); ++f) {
    for (int v : mesh.faces[f]) incident[v].push_back(f);
  }
  std::vector<char> thin(mesh.vertices.size(), 0);
  std::vector<Tree::Primitive_id> hits;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vec3 d = reach[i] * directions[i];
    if (!(d.squaredNorm() > 0)) continue;
    // A short segment through the vertex meets few boxes: much cheaper than a ray to the first hit.
    const Segment segment(point(mesh.vertices[i] - d), point(mesh.vertices[i] + d));
    hits.clear();
    tree.all_intersected_primitives(segment, std::back_inserter(hits));
    for (const auto id : hits) {
      // The faces around the vertex contain it: they are not another sheet of the surface.
      const int f = int(id - triangles.begin());
      if (std::find(incident[i].begin(), incident[i].end(), f) == incident[i].end()) {
        thin[i] = 1;
        break;
      }
    }
  }
  return thin;
}

}  // namespace foliate::detail
