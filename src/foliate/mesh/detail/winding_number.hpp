#pragma once
// Generalized winding number of a closed triangle mesh (Jacobson et al. 2013): the signed solid angle of
// every face seen from p, over 4 pi. 1 inside an outward shell, 0 outside, whatever the triangle layout,
// and it needs no ray. Internal to the mesh stage.
#include <cmath>
#include <vector>

#include "foliate/mesh/surface_mesh.hpp"

namespace foliate::detail {

/// Solid angle of triangle (a, b, c) seen from the origin (Van Oosterom and Strackee 1983), signed by
/// the triangle's orientation.
inline double solid_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double num = a.dot(b.cross(c));
  const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
  return 2.0 * std::atan2(num, den);
}

inline double winding_number(const std::vector<Vec3>& vertices, const std::vector<Face>& faces,
                             const Vec3& p) {
  double sum = 0.0;
  for (const Face& f : faces) sum += solid_angle(vertices[f[0]] - p, vertices[f[1]] - p, vertices[f[2]] - p);
  return sum / (4.0 * M_PI);
}

}  // namespace foliate::detail
