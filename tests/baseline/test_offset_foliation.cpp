#include <catch2/catch.hpp>
#include <cmath>

#include "foliate/baseline/offset_foliation.hpp"
#include "foliate/core/errors.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/metrics/moments.hpp"
#include "foliate/metrics/nesting.hpp"
#include "foliate/metrics/shape.hpp"

using namespace foliate;

namespace {

/// The input followed by the offsets, outermost first: the sequence the runs' nesting figures count.
std::vector<SurfaceMesh> with_input(const SurfaceMesh& input, const OffsetFoliation& f) {
  std::vector<SurfaceMesh> seq{input};
  for (const OffsetLeaf& l : f.leaves) seq.push_back(l.mesh);
  return seq;
}

}  // namespace

TEST_CASE("offsets of a sphere are concentric spheres of radius R f^(1/3), nested", "[baseline]") {
  const Vec3 c(0.1, 0.05, 0.0);
  const double R = 0.5;
  const SurfaceMesh sphere = make_sphere(R, 5, c);
  const std::vector<double> fractions{0.8, 0.5, 0.2, 0.05};
  Interrupter never;
  OffsetFoliationOptions o;
  o.resolution = 64;
  const OffsetFoliation f = offset_foliation(sphere, fractions, o, never);
  REQUIRE(f.voxel_size == Approx(2 * R / 64).epsilon(1e-3));
  REQUIRE(f.leaves.size() == fractions.size());
  REQUIRE(f.stats.seconds.count("grid_build") == 1);
  REQUIRE(f.total_s > 0);
  for (const OffsetLeaf& l : f.leaves) {
    INFO("fraction " << l.target_fraction);
    // Analytic: the inward offset of a sphere at distance d is the sphere of radius R - d, which encloses the
    // fraction ((R - d) / R)^3.
    const double r = R * std::cbrt(l.target_fraction);
    REQUIRE(l.iso == Approx(r - R).margin(0.5 * f.voxel_size));
    for (const Vec3& v : l.mesh.vertices) REQUIRE(std::abs((v - c).norm() - r) < f.voxel_size);
    REQUIRE(l.volume_fraction == Approx(l.target_fraction).epsilon(2e-3));
    REQUIRE(l.volume == Approx(enclosed_volume(l.mesh)));
    REQUIRE(l.components == 1);
    REQUIRE(l.genus == 0);
    REQUIRE(l.nonmanifold_edges == 0);
  }
  REQUIRE(nesting_violations(with_input(sphere, f)) == 0);
}

TEST_CASE("offsets of a dumbbell split into its two balls and do not become round", "[baseline]") {
  // Balls of radius 0.4 at z = -0.6 and 0.6 and a neck of radius 0.15: offsets deeper than the neck's radius
  // are two balls, about 12 % of the volume at an offset of 0.2.
  const SurfaceMesh dumbbell = make_dumbbell(0.4, 0.6, 0.15, 96, 64);
  Interrupter never;
  OffsetFoliationOptions o;
  o.resolution = 96;
  const OffsetFoliation f = offset_foliation(dumbbell, {0.8, 0.4, 0.1, 0.04}, o, never);
  REQUIRE(f.leaves[0].components == 1);
  REQUIRE(f.leaves[2].components == 2);
  REQUIRE(f.leaves[3].components == 2);
  for (const OffsetLeaf& l : f.leaves) {
    INFO("fraction " << l.target_fraction);
    REQUIRE(l.nonmanifold_edges == 0);
    REQUIRE(l.genus == 0);
    REQUIRE(l.volume_fraction == Approx(l.target_fraction).epsilon(2e-3));
  }
  // Analytic: on the outer half of each ball (|z| > 0.6) the nearest input point is on that ball, so the last
  // leaf is there the sphere of radius 0.4 - d about its centre, d = -iso the offset distance.
  const OffsetLeaf& last = f.leaves.back();
  int outer = 0;
  for (const Vec3& v : last.mesh.vertices) {
    if (std::abs(v.z()) <= 0.6) continue;
    ++outer;
    const Vec3 centre(0, 0, v.z() > 0 ? 0.6 : -0.6);
    REQUIRE(std::abs((v - centre).norm() - (0.4 + last.iso)) < f.voxel_size);
  }
  REQUIRE(outer > 100);
  // About its own centroid (the origin) the last leaf is far from round: the flow's leaves end below 0.01.
  const VolumeMoments m = volume_moments(last.mesh);
  REQUIRE(radial_extent(last.mesh, m.first / m.volume).deviation() > 0.3);
  REQUIRE(nesting_violations(with_input(dumbbell, f)) == 0);
}

TEST_CASE("offset baseline errors are typed", "[baseline]") {
  const SurfaceMesh sphere = make_sphere(0.5, 3);
  Interrupter never;
  OffsetFoliationOptions o;
  o.resolution = 32;
  REQUIRE_THROWS_AS(offset_foliation(sphere, {1.0}, o, never), UsageError);
  REQUIRE_THROWS_AS(offset_foliation(sphere, {0.0}, o, never), UsageError);
  REQUIRE_THROWS_AS(offset_foliation(SurfaceMesh{}, {0.5}, o, never), InvalidInput);
  SurfaceMesh inward = sphere;
  flip_orientation(inward);
  REQUIRE_THROWS_AS(offset_foliation(inward, {0.5}, o, never), InvalidInput);
  // Below one voxel's worth of volume the offset would vanish on the grid.
  REQUIRE_THROWS_AS(offset_foliation(sphere, {1e-7}, o, never), SolverError);
  OffsetFoliationOptions coarse;
  coarse.resolution = 4;
  REQUIRE_THROWS_AS(offset_foliation(sphere, {0.5}, coarse, never), UsageError);
  FlagInterrupter stop;
  stop.request();
  REQUIRE_THROWS_AS(offset_foliation(sphere, {0.5}, o, stop), Interrupted);
}
