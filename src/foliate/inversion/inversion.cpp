#include "foliate/inversion/inversion.hpp"

#include <cmath>

#include "foliate/core/errors.hpp"

namespace foliate {

Frame make_frame(const SurfaceMesh& mesh, const Vec3& center, const FrameOptions& options) {
  double r = 0.0;
  for (const Vec3& v : mesh.vertices) r = std::max(r, (v - center).norm());
  if (!(r > 0.0) || !std::isfinite(r)) throw InvalidInput("cannot build a frame: the mesh has no extent");
  if (!(options.margin > 1.0)) throw UsageError("frame margin must be greater than 1");
  return Frame{center, options.margin * r};
}

Eigen::Matrix3d invert_jacobian(const Vec3& x) {
  const double r2 = x.squaredNorm();
  return (Eigen::Matrix3d::Identity() - 2.0 * x * x.transpose() / r2) / r2;
}

SurfaceMesh invert_mesh(const SurfaceMesh& mesh) {
  SurfaceMesh out;
  out.vertices.reserve(mesh.vertices.size());
  for (const Vec3& v : mesh.vertices) {
    if (v.squaredNorm() == 0.0) throw InvalidInput("cannot invert a mesh through a vertex at the injection point");
    out.vertices.push_back(invert(v));
  }
  out.faces = mesh.faces;
  return out;
}

SurfaceMesh to_inverted(const SurfaceMesh& original, const Frame& frame) {
  SurfaceMesh n = original;
  for (Vec3& v : n.vertices) v = frame.normalize(v);
  return invert_mesh(n);
}

SurfaceMesh from_inverted(const SurfaceMesh& inverted, const Frame& frame) {
  SurfaceMesh out = invert_mesh(inverted);
  for (Vec3& v : out.vertices) v = frame.denormalize(v);
  return out;
}

Sphere invert_sphere(const Sphere& s) {
  const double d = s.center.squaredNorm() - s.radius * s.radius;
  if (d == 0.0) throw InvalidInput("a sphere through the origin inverts to a plane");
  return Sphere{s.center / d, s.radius / std::abs(d)};
}

}  // namespace foliate
