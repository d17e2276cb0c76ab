#include <catch2/catch.hpp>
#include <cmath>

#include "foliate/leaves/leaf.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"

using namespace foliate;

namespace {

// Flow states whose free surfaces are centred spheres of radius 1/r_k in inverted coordinates: their leaves
// are spheres of radius scale * r_k about the frame centre.
std::vector<FlowStep> sphere_steps(const std::vector<double>& leaf_radii) {
  std::vector<FlowStep> steps;
  for (std::size_t k = 0; k < leaf_radii.size(); ++k) {
    FlowStep s;
    s.step = int(k);
    s.time = 0.1 * k;
    s.surface = make_sphere(1.0 / leaf_radii[k], 3);
    s.inverted_volume = enclosed_volume(s.surface);
    s.original_volume = enclosed_volume(invert_mesh(s.surface));  // as the driver measures it
    steps.push_back(std::move(s));
  }
  return steps;
}

}  // namespace

TEST_CASE("a leaf is the free surface inverted back and un-normalized", "[leaves]") {
  const Frame frame{Vec3(1, 2, 3), 2.0};
  const auto steps = sphere_steps({0.5});
  const Leaf leaf = extract_leaf(steps[0], frame);
  for (const Vec3& v : leaf.mesh.vertices) REQUIRE((v - frame.center).norm() == Approx(1.0));
  // Analytic: the subdivision-3 polygon's volume is 0.86 % below the ball's.
  REQUIRE(leaf.volume == Approx(4.0 / 3.0 * M_PI).epsilon(0.02));
  REQUIRE(leaf.volume > 0);  // outward after inversion back
  REQUIRE(leaf.genus == 0);
  REQUIRE(leaf.mesh.faces.size() == steps[0].surface.faces.size());
}

TEST_CASE("leaves are chosen evenly by enclosed original volume, first and last included", "[leaves]") {
  // Leaf volumes proportional to r^3: choose radii whose cubes are uneven in step index.
  std::vector<double> radii;
  for (int k = 0; k <= 40; ++k) radii.push_back(0.9 * std::pow(0.97, k));
  const auto steps = sphere_steps(radii);
  const std::vector<int> chosen = select_leaf_steps(steps, 5);
  REQUIRE(chosen.size() == 5);
  REQUIRE(chosen.front() == 0);
  REQUIRE(chosen.back() == 40);
  const double v0 = std::pow(radii.front(), 3), v1 = std::pow(radii.back(), 3);
  for (int k = 1; k < 4; ++k) {
    const double target = v0 + (v1 - v0) * k / 4;
    // The chosen step is the closest available one to the target volume.
    const double got = std::pow(radii[chosen[k]], 3);
    // 1e-3: slack for ties (neighbouring r^3 differ by 9 % here); the polygons' volumes are one constant times r^3, so
    // the choice is r^3's.
    for (int i = 1; i < 40; ++i) REQUIRE(std::abs(got - target) <= std::abs(std::pow(radii[i], 3) - target) + 1e-3);
  }
  REQUIRE(select_leaf_steps(steps, 0).size() == steps.size());
  REQUIRE(select_leaf_steps(steps, 100).size() == steps.size());
  REQUIRE(select_leaf_steps(steps, 1) == std::vector<int>{40});
}
