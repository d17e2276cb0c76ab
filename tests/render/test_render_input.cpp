#include <catch2/catch.hpp>

#include "foliate/core/errors.hpp"
#include "foliate/render/render_input.hpp"

using namespace foliate;

TEST_CASE("parse_plane reads axis names and a,b,c,d", "[render]") {
  const Vec3 through(1, 2, 3);
  const Plane x = parse_plane("x", through);
  CHECK(x.normal == Vec3::UnitX());
  CHECK(x.signed_distance(through) == 0.0);
  CHECK(parse_plane("y", through).signed_distance(Vec3(0, 5, 0)) == 3.0);
  CHECK(describe_plane(parse_plane("z", through)) == "z = 3");

  const Plane p = parse_plane("0,0,2,-1", through);  // 2z - 1 = 0: z = 0.5, whatever `through` is
  // Round-off (Eigen's isApprox: 1e-12 relative).
  CHECK(p.normal.isApprox(Vec3::UnitZ()));
  // Round-off.
  CHECK(p.signed_distance(Vec3(7, 7, 0.5)) == Approx(0.0).margin(1e-15));
  CHECK(describe_plane(p) == "z = 0.5");

  const Plane t = parse_plane(" 3, 4 ,0, 10 ", through);
  CHECK(t.normal.isApprox(Vec3(0.6, 0.8, 0)));
  CHECK(t.offset == Approx(2.0));
  CHECK(describe_plane(t) == "0.6x + 0.8y + 0z + 2 = 0");
  CHECK(describe_plane(parse_plane("1,-1,0,-2", through)) == "0.7071x - 0.7071y + 0z - 1.414 = 0");

  for (const char* bad :
       {"", "w", "xy", "1,2", "1,2,3", "1,2,3,4,5", "0,0,0,1", "a,b,c,d", "1;2;3;4", "nan,0,1,0"})
    CHECK_THROWS_AS(parse_plane(bad, through), UsageError);
}
