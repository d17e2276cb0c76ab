// Closest-point projection onto the free surface with a CGAL AABB tree (Section 2.6).
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <Eigen/Dense>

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
