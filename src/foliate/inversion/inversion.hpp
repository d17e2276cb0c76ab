#pragma once
// Normalization and Moebius inversion through the unit sphere (paper, Sections 1.2 and 2.3; method notes, 1).
#include <Eigen/Core>

#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

/// x_normalized = (x - center) / scale; the injection point becomes the origin and the mesh lies in the unit ball.
struct Frame {
  Vec3 center = Vec3::Zero();
  double scale = 1.0;

  Vec3 normalize(const Vec3& x) const { return (x - center) / scale; }
  Vec3 denormalize(const Vec3& x) const { return center + scale * x; }
};

struct FrameOptions {
  /// scale = margin * max |x - center|: the mesh lies strictly inside the unit ball (paper, Section 3).
  double margin = 1.05;
};

/// The frame for `mesh` with the injection point `center`.
Frame make_frame(const SurfaceMesh& mesh, const Vec3& center, const FrameOptions& options = {});

/// I(x) = x / |x|^2. Its own inverse; maps spheres to spheres and the unit ball's inside to its outside.
inline Vec3 invert(const Vec3& x) { return x / x.squaredNorm(); }

/// The Jacobian of I at x: (I - 2 x x^T / |x|^2) / |x|^2, a scaled reflection (so I is conformal).
Eigen::Matrix3d invert_jacobian(const Vec3& x);

/// Pushes the tangent vector v at x forward through I.
inline Vec3 invert_vector(const Vec3& x, const Vec3& v) { return invert_jacobian(x) * v; }

/// Inverts every vertex and keeps every face's vertex order. For a surface enclosing the origin the bounded
/// side of the image is the image of the exterior; I reverses orientation, and that reversal cancels the
/// swap of sides, so the kept order is outward for the new bounded side (a centred sphere only scales).
/// The method notes (section 1, step 3) say to flip: that is wrong, and the tests check the volume sign.
SurfaceMesh invert_mesh(const SurfaceMesh& mesh);

/// Original coordinates to the inverted domain: normalize, then invert.
SurfaceMesh to_inverted(const SurfaceMesh& original, const Frame& frame);

/// The inverse: invert, then un-normalize.
SurfaceMesh from_inverted(const SurfaceMesh& inverted, const Frame& frame);

/// The image under I of a flat triangle is a patch of a sphere, so the flat triangles of invert_mesh()
/// depart from the exact image of the surface by up to about e^2 / (3 r^3) for an edge e at distance r from
/// the origin: near the injection point that is many times the edge's own image. Splits the edges of the
/// inverted surface `inverted` at the image of their midpoint in the other space (I is its own inverse)
/// until no edge's midpoint lies farther than `tolerance` from the image of its preimage's midpoint, at
/// most `max_rounds` rounds (each halves every offending edge, so the departure shrinks fourfold). Faces
/// with split edges are replaced by the standard 2-, 3- and 4-triangle templates: closed and oriented stay so.
SurfaceMesh refine_inverted(const SurfaceMesh& inverted, double tolerance, int max_rounds = 8);

/// A sphere (centre, radius) in normalized coordinates not through the origin maps under I to the sphere
/// with centre c / (|c|^2 - r^2) and radius r / ||c|^2 - r^2|.
struct Sphere {
  Vec3 center;
  double radius;
};
Sphere invert_sphere(const Sphere& s);

}  // namespace foliate
