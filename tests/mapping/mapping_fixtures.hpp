#pragma once
// Nested leaves built in code, for the mapping tests: star-shaped about the origin and triangulated unlike the
// input, shrinking from the default shape to a sphere, plus a smooth deformation for a second pose.
#include <cmath>
#include <vector>

#include "foliate/mapping/detail/triangle_bvh.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"

namespace foliate::test {

/// Leaf k of n (k = 0 is `input` itself): along each direction u the radius goes from the input's r0(u) to
/// `final_radius` as R + (r0 - R) (1 - s)^(1 + 0.6 u_x), s = k / (n - 1): strictly decreasing in k wherever
/// r0 > R, so the leaves are nested; the exponent varies with u so the leaves are not mere blends.
inline std::vector<SurfaceMesh> star_leaves(const SurfaceMesh& input, int n, double final_radius,
                                            int sphere_subdivisions) {
  const detail::TriangleBvh tree(input);
  // Rotated so the leaves' vertex directions are not the input's (both are subdivided icosahedra).
  SurfaceMesh sphere = make_sphere(1.0, sphere_subdivisions);
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  for (Vec3& v : sphere.vertices) v = turn * v;
  std::vector<double> r0(sphere.vertices.size());
  for (size_t i = 0; i < r0.size(); ++i) r0[i] = tree.first_hit(Vec3::Zero(), sphere.vertices[i]).t;
  std::vector<SurfaceMesh> leaves{input};
  for (int k = 1; k < n; ++k) {
    const double s = double(k) / (n - 1);
    SurfaceMesh leaf = sphere;
    for (size_t i = 0; i < r0.size(); ++i) {
      const Vec3& u = sphere.vertices[i];
      const double r = final_radius + (r0[i] - final_radius) * std::pow(1.0 - s, 1.0 + 0.6 * u.x());
      leaf.vertices[i] = r * u;
    }
    leaves.push_back(std::move(leaf));
  }
  return leaves;
}

/// A smooth deformation ("second pose"): a twist about z growing with z, a bend in x, and a stretch.
inline Vec3 pose_b(const Vec3& p) {
  const double a = 0.5 * p.z();
  const Vec3 q(std::cos(a) * p.x() - std::sin(a) * p.y(), std::sin(a) * p.x() + std::cos(a) * p.y(), p.z());
  return Vec3(q.x() + 0.15 * std::sin(2.0 * q.y()), 1.2 * q.y(), q.z() + 0.1 * q.x() * q.x()) + Vec3(0.3, -0.1, 0.2);
}

inline SurfaceMesh deformed(SurfaceMesh m) {
  for (Vec3& v : m.vertices) v = pose_b(v);
  return m;
}

}  // namespace foliate::test
