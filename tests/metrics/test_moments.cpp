#include <catch2/catch.hpp>
#include <cmath>

#include "foliate/mesh/shapes.hpp"
#include "foliate/metrics/moments.hpp"
#include "foliate/metrics/shape.hpp"

using namespace foliate;

TEST_CASE("moments of a sphere and an ellipsoid match the analytic integrals", "[metrics]") {
  const Vec3 c(0.3, -0.2, 0.5);
  const double r = 0.7;
  const VolumeMoments s = volume_moments(make_sphere(r, 6, c));
  const double vol = 4.0 / 3.0 * M_PI * r * r * r;
  // Analytic: the subdivision-6 polygon's volume is 0.013 % short; second moments twice that.
  REQUIRE(s.volume == Approx(vol).epsilon(1e-3));
  REQUIRE((s.first - vol * c).norm() < 1e-3 * vol);
  // int x_i x_j = vol (c_i c_j + r^2/5 delta_ij)
  const Eigen::Matrix3d expect = vol * (c * c.transpose() + r * r / 5 * Eigen::Matrix3d::Identity());
  REQUIRE((s.second - expect).norm() < 2e-3 * expect.norm());

  const Vec3 ax(0.5, 0.3, 0.2);
  const VolumeMoments e = volume_moments(make_ellipsoid(ax, 6));
  const double ve = 4.0 / 3.0 * M_PI * ax.prod();
  const auto q = e.traceless();
  // Analytic: the subdivision-6 polygon (above); q[2] vanishes by symmetry up to round-off.
  REQUIRE(q[0] == Approx(ve / 5 * (ax.x() * ax.x() - ax.y() * ax.y())).epsilon(3e-3));
  REQUIRE(q[1] == Approx(ve / 5 * (ax.y() * ax.y() - ax.z() * ax.z())).epsilon(3e-3));
  REQUIRE(std::abs(q[2]) < 1e-6 * ve);
}

TEST_CASE("first-moment drift of a translation is its length over the cube root of the volume", "[metrics]") {
  // Translating the solid by t adds vol t to the first moment: drift |vol t| / vol^(4/3) = |t| / vol^(1/3).
  const SurfaceMesh a = make_sphere(0.5, 4, Vec3(0.1, 0, 0));
  const VolumeMoments m = volume_moments(a);
  SurfaceMesh b = a;
  for (Vec3& v : b.vertices) v += Vec3(0.01, 0, 0);
  const double d1 = first_moment_drift(m, volume_moments(b));
  // Round-off: drift of a shift is shift / vol^(1/3) exactly.
  REQUIRE(d1 == Approx(0.01 / std::cbrt(m.volume)).epsilon(1e-9));
  // Dimensionless: scaling both states by 3 leaves it unchanged.
  SurfaceMesh a2 = a, b2 = b;
  for (Vec3& v : a2.vertices) v *= 3;
  for (Vec3& v : b2.vertices) v *= 3;
  REQUIRE(first_moment_drift(volume_moments(a2), volume_moments(b2)) == Approx(d1).epsilon(1e-9));
}

TEST_CASE("radial extent: zero deviation for a centred sphere", "[metrics]") {
  // Round-off: the icosphere's vertices lie on the sphere; min and max below are exact.
  REQUIRE(radial_extent(make_sphere(2, 3), Vec3::Zero()).deviation() < 1e-12);
  const RadialExtent e = radial_extent(make_sphere(1, 4, Vec3(0.1, 0, 0)), Vec3::Zero());
  REQUIRE(e.min == Approx(0.9).epsilon(1e-9));
  REQUIRE(e.max == Approx(1.1).epsilon(1e-9));
}
