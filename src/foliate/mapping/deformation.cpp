#include "foliate/mapping/deformation.hpp"

#include <cmath>

#include "foliate/core/errors.hpp"
#include "foliate/mesh/measures.hpp"

namespace foliate {

SurfaceMesh smooth_deformation(const SurfaceMesh& mesh, double amount) {
  if (!(std::abs(amount) <= 0.5)) throw UsageError("smooth deformation: |amount| must be at most 0.5");
  const BoundingBox box = bounding_box(mesh);
  const Vec3 centre = 0.5 * (box.min + box.max);
  const double size = 0.5 * box.diagonal();
  SurfaceMesh out = mesh;
  for (Vec3& v : out.vertices) {
    // Unit-free coordinates about the box centre; each step below has Jacobian determinant 1 except the stretch.
    const Vec3 p = (v - centre) / size;
    const double a = amount * 1.5 * p.z();
    Vec3 q(std::cos(a) * p.x() - std::sin(a) * p.y(), std::sin(a) * p.x() + std::cos(a) * p.y(), p.z());
    q.x() += 0.3 * amount * std::sin(2.0 * q.y());
    q.z() += 0.3 * amount * q.x() * q.x();
    q.y() *= 1.0 + 0.2 * amount;
    v = centre + size * q;
  }
  return out;
}

}  // namespace foliate
