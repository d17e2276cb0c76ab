#pragma once
// Shapes built in code: the embedded default input and the test shapes. All closed, outward-oriented.
#include <functional>
#include <optional>
#include <string>
#include <vector>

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

/// The surface {f = 0} of an implicit solid {f < 0} inside the box [lo, hi] (f >= 0 on the box), with edges of about `h`: marching
/// tetrahedra on the lattice of spacing h (samples within 0.2 h of zero pushed off it, so that no vertex comes
/// near a lattice point and no triangle is a sliver), then three rounds of smoothing, each vertex moved to its
/// ring's centroid and projected back onto {f = 0} by a Newton step. `f` should be close to a signed distance.
SurfaceMesh make_implicit_surface(const std::function<double(const Vec3&)>& f, const Vec3& lo, const Vec3& hi,
                                  double h);

/// A hole through a plate: its centre in the plate's (x, y) plane and its radius.
struct PlateHole {
  double x = 0, y = 0, radius = 0;
};

/// The plate |x| < a, |y| < b, |z| < c (half extents `half`) with its edges rounded by c and the cylindrical
/// `holes` through it along z, their rims rounded by c / 2: a solid of genus holes.size() (the holes must
/// lie inside the plate, apart from each other by more than c). Edges of about `h`.
SurfaceMesh make_holed_plate(const Vec3& half, const std::vector<PlateHole>& holes, double h);

/// Two solid tori of tube radius `minor` about parallel z axes at x = -major and x = +major, fused where they
/// meet: a solid of genus 2. Edges of about `h`.
SurfaceMesh make_double_torus(double major, double minor, double h);

/// A ball of radius `body` about the origin with three limbs, capsules of radius `limb` from the origin out to
/// `reach` along three directions 120 degrees apart in azimuth and tilted by 20 degrees out of the xy plane,
/// blended into the ball over `limb`: a genus-0 solid whose thin parts lie far from its deep interior. Edges of
/// about `h`.
SurfaceMesh make_limbs_shape(double body, double limb, double reach, double h);

/// The embedded default input: a unit-size genus-0 solid, star-shaped about the origin but clearly
/// non-convex (a sphere with three large smooth bumps and two dents). `subdivisions` sets the density.
SurfaceMesh make_default_shape(int subdivisions = 4);

/// The shapes `foliate run builtin:NAME` takes, unit-sized like the default shape: "default", "sphere",
/// "bumpy", "torus", "limbs" (make_limbs_shape: thin parts far from the source), and for the surgery
/// (docs/fem.md, "High genus") "double-torus" (genus 2), "plate3", "plate4" and "plate5" (genus 3 to 5, holes
/// of different sizes, so that their handles pinch at different steps).
/// std::nullopt for another name.
std::optional<SurfaceMesh> builtin_shape(const std::string& name);

/// The names builtin_shape() takes, in the order above.
std::vector<std::string> builtin_shape_names();

}  // namespace foliate
