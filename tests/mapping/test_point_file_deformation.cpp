#include <catch2/catch.hpp>
#include <fstream>
#include <limits>

#include "foliate/core/errors.hpp"
#include "foliate/mapping/deformation.hpp"
#include "foliate/mapping/point_file.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "test_support.hpp"

using namespace foliate;

TEST_CASE("point files round-trip exactly and name the bad line", "[mapping]") {
  const auto dir = test::scratch_dir("mapping_points");
  const std::vector<Vec3> p{Vec3(0.1, -2.5e-7, 3.0), Vec3(1.0 / 3.0, 2.0 / 7.0, -1e10)};
  write_points_xyz(dir / "p.xyz", p);
  REQUIRE(read_points_xyz(dir / "p.xyz") == p);
  // Undefined images are written as nan lines, so line i still answers point i.
  write_points_xyz(dir / "q.xyz", {Vec3::Constant(std::numeric_limits<double>::quiet_NaN()), p[0]});
  REQUIRE_THROWS_AS(read_points_xyz(dir / "q.xyz"), InvalidInput);
  { std::ofstream(dir / "c.xyz") << "# comment\n\n1 2 3\n4 5\n"; }
  try {
    read_points_xyz(dir / "c.xyz");
    FAIL("expected InvalidInput");
  } catch (const InvalidInput& e) {
    REQUIRE(std::string(e.what()).find("line 4") != std::string::npos);
  }
  REQUIRE_THROWS_AS(read_points_xyz(dir / "missing.xyz"), InputUnreadable);
}

TEST_CASE("the smooth deformation keeps orientation and scales volume by its Jacobian", "[mapping]") {
  const SurfaceMesh m = make_default_shape(5);
  const SurfaceMesh same = smooth_deformation(m, 0.0);
  // Round-off: amount 0 is the identity.
  for (size_t i = 0; i < m.vertices.size(); ++i) REQUIRE((same.vertices[i] - m.vertices[i]).norm() < 1e-15);
  const SurfaceMesh d = smooth_deformation(m, 0.3);
  REQUIRE(d.faces == m.faces);
  // Jacobian determinant 1 + 0.2 amount everywhere: the enclosed volume scales by it (up to the polygon).
  // Analytic: Jacobian 1.06 exactly; 2e-3 allows for the polygon's chords, which the map bends (O(edge^2)).
  REQUIRE(enclosed_volume(d) / enclosed_volume(m) == Approx(1.06).epsilon(2e-3));
  REQUIRE((d.vertices[10] - m.vertices[10]).norm() > 1e-3);
  REQUIRE_THROWS_AS(smooth_deformation(m, 0.8), UsageError);
}
