#pragma once
// Shapes built in code: the embedded default input and the test shapes. All closed, outward-oriented.
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

/// Unit sphere from an icosahedron subdivided `subdivisions` times (20 * 4^s faces), then scaled.
SurfaceMesh make_sphere(double radius, int subdivisions, const Vec3& center = Vec3::Zero());

/// Axis-aligned ellipsoid with semi-axes `radii`.
SurfaceMesh make_ellipsoid(const Vec3& radii, int subdivisions, const Vec3& center = Vec3::Zero());

/// Sphere whose radius is r(u) = radius * (1 + amplitude * Y(u)) for a real spherical harmonic Y
/// of degree `degree` (order 0, unnormalized Legendre P_l(cos theta)); used for the R^-(l+2) decay check.
SurfaceMesh make_harmonic_sphere(double radius, int degree, double amplitude, int subdivisions);

/// Solid torus about the z axis with tube radius `minor` < `major`; `nu` x `nv` quads split in two.
SurfaceMesh make_torus(double major, double minor, int nu, int nv, const Vec3& center = Vec3::Zero());

/// Two balls of radius `bulb` centred at z = -separation and z = +separation (separation > bulb), joined by a
/// neck of radius `neck` < bulb: the surface of revolution whose profile is the smooth maximum
/// (s1^8 + s2^8 + n^8)^(1/8) of the balls' profiles s1, s2 and the neck's n (neck between the centres only).
/// `rings` latitude rings (denser at the poles) of `segments` vertices each.
SurfaceMesh make_dumbbell(double bulb, double separation, double neck, int rings, int segments);

/// The embedded default input: a unit-size genus-0 solid, star-shaped about the origin but clearly
/// non-convex (a sphere with three large smooth bumps and two dents). `subdivisions` sets the density.
SurfaceMesh make_default_shape(int subdivisions = 4);

}  // namespace foliate
