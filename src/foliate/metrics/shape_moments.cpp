#include <algorithm>
#include <cmath>
#include <limits>

#include "foliate/metrics/moments.hpp"
#include "foliate/metrics/shape.hpp"

namespace foliate {

RadialExtent radial_extent(const SurfaceMesh& mesh, const Vec3& center) {
  RadialExtent e;
  if (mesh.vertices.empty()) return e;
  e.min = std::numeric_limits<double>::infinity();
  double sum = 0.0;
  for (const Vec3& v : mesh.vertices) {
    const double r = (v - center).norm();
    e.min = std::min(e.min, r);
    e.max = std::max(e.max, r);
    sum += r;
  }
  e.mean = sum / mesh.vertices.size();
  return e;
}

std::array<double, 5> VolumeMoments::traceless() const {
  return {second(0, 0) - second(1, 1), second(1, 1) - second(2, 2), second(0, 1), second(1, 2), second(2, 0)};
}

VolumeMoments volume_moments(const SurfaceMesh& mesh) {
  // Exact integrals over the signed tetrahedron (0, a, b, c): with d = det[a b c],
  //   int 1 = d/6,  int x = d/24 (a+b+c),  int x x^T = d/120 (sum_i v_i v_i^T + s s^T), s = a+b+c.
  VolumeMoments m;
  for (const Face& f : mesh.faces) {
    const Vec3& a = mesh.vertices[f[0]];
    const Vec3& b = mesh.vertices[f[1]];
    const Vec3& c = mesh.vertices[f[2]];
    const double d = a.dot(b.cross(c));
    const Vec3 s = a + b + c;
    m.volume += d / 6.0;
    m.first += d / 24.0 * s;
    m.second += d / 120.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  return m;
}

double first_moment_drift(const VolumeMoments& initial, const VolumeMoments& current) {
  return (current.first - initial.first).norm() / std::pow(std::abs(current.volume), 4.0 / 3.0);
}

double quadratic_moment_drift(const VolumeMoments& initial, const VolumeMoments& current) {
  const auto q0 = initial.traceless(), q1 = current.traceless();
  double worst = 0.0;
  for (int k = 0; k < 5; ++k) worst = std::max(worst, std::abs(q1[k] - q0[k]));
  return worst / std::pow(std::abs(current.volume), 5.0 / 3.0);
}

}  // namespace foliate
