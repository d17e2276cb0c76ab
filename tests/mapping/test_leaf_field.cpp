#include <catch2/catch.hpp>
#include <openvdb/openvdb.h>

#include <cmath>
#include <random>

#include "foliate/core/errors.hpp"
#include "foliate/mapping/leaf_field.hpp"
#include "foliate/mesh/measures.hpp"
#include "mapping_fixtures.hpp"
#include "test_support.hpp"

using namespace foliate;

namespace {

openvdb::FloatGrid::Ptr read_float_grid(const std::filesystem::path& file, const std::string& name) {
  openvdb::initialize();
  openvdb::io::File in(file.string());
  in.open();
  openvdb::FloatGrid::Ptr grid = openvdb::gridPtrCast<openvdb::FloatGrid>(in.readGrid(name));
  in.close();
  return grid;
}

}  // namespace

TEST_CASE("the leaf parameter is k on leaf k and monotone along rays from the injection point", "[mapping]") {
  const SurfaceMesh input = make_default_shape(3);
  const int n = 7;
  const LeafField field(test::star_leaves(input, n, 0.15, 4), Vec3::Zero());
  REQUIRE(std::isnan(field.leaf_parameter(Vec3(2, 0, 0))));
  REQUIRE(field.leaf_parameter(Vec3::Zero()) == double(n));
  // Just inside each leaf, at its vertices: the parameter is k (to first order in the offset).
  for (int k = 1; k < n; ++k) {
    const SurfaceMesh& leaf = field.leaves()[k];
    for (size_t v = 0; v < leaf.vertices.size(); v += 37) {
      // 1e-4: a point 1e-7 inside leaf k lies that close to it; the field is linear between leaves.
      REQUIRE(field.leaf_parameter(leaf.vertices[v] * (1 - 1e-7)) == Approx(double(k)).margin(1e-4));
    }
  }
  // Along rays from the source the parameter decreases strictly from n to 0, then is undefined.
  std::mt19937 rng(1);
  std::normal_distribution<double> g;
  for (int ray = 0; ray < 40; ++ray) {
    const Vec3 dir = Vec3(g(rng), g(rng), g(rng)).normalized();
    double prev = double(n) + 1;
    bool left = false;
    for (int i = 1; i <= 300; ++i) {
      const double value = field.leaf_parameter(dir * (1.2 * i / 300));
      if (std::isnan(value)) {
        left = true;
        continue;
      }
      INFO("ray " << ray << " sample " << i);
      REQUIRE_FALSE(left);
      REQUIRE(value < prev);
      prev = value;
    }
    REQUIRE(left);
  }
}

TEST_CASE("the foliation field is written as an OpenVDB grid that reads back", "[mapping]") {
  const SurfaceMesh input = make_default_shape(3);
  const LeafField field(test::star_leaves(input, 5, 0.15, 3), Vec3::Zero());
  const auto file = test::scratch_dir("mapping_field") / "field.vdb";
  LeafFieldGridOptions o;
  o.voxel_size = 0.04;
  const Stats stats = write_leaf_field_vdb(file, field, o);
  const openvdb::FloatGrid::Ptr grid = read_float_grid(file, "leaf_parameter");
  REQUIRE(grid);
  REQUIRE(grid->metaValue<int>("leaf_count") == 5);
  REQUIRE(double(grid->activeVoxelCount()) == stats.counts.at("field_active_voxels"));
  // Every active voxel holds the field at its centre; the active count is the voxel centres inside the input.
  const double h = grid->voxelSize()[0];
  REQUIRE(h == Approx(0.04 * bounding_box(input).diagonal()));
  const double box_volume = enclosed_volume(input) / (h * h * h);
  // 0.05: counting voxel centres inside errs by a fraction of the boundary voxels; this test's own bound.
  REQUIRE(double(grid->activeVoxelCount()) == Approx(box_volume).epsilon(0.05));
  int checked = 0;
  for (auto it = grid->cbeginValueOn(); it; ++it) {
    const openvdb::Vec3d w = grid->indexToWorld(it.getCoord());
    REQUIRE(*it == float(field.leaf_parameter(Vec3(w.x(), w.y(), w.z()))));
    ++checked;
  }
  REQUIRE(checked > 1000);
}

TEST_CASE("arrival time: the leaf times on the leaves, linear between, undefined inside the last leaf", "[mapping]") {
  const std::vector<double> times{0.0, 0.1, 0.3, 0.6};
  CHECK(arrival_time(0.0, times) == 0.0);
  CHECK(arrival_time(1.0, times) == Approx(0.1));
  CHECK(arrival_time(1.5, times) == Approx(0.2));
  CHECK(arrival_time(3.0, times) == Approx(0.6));
  CHECK(std::isnan(arrival_time(3.2, times)));  // inside the last leaf: not reached during the run
  CHECK(std::isnan(arrival_time(std::nan(""), times)));
  double prev = -1;
  for (int i = 0; i <= 30; ++i) {
    const double t = arrival_time(0.1 * i, times);
    CHECK(t > prev);
    prev = t;
  }
}

TEST_CASE("the field file holds the arrival time of the front beside the leaf parameter", "[mapping]") {
  const SurfaceMesh input = make_default_shape(3);
  const LeafField field(test::star_leaves(input, 5, 0.15, 3), Vec3::Zero());
  const auto file = test::scratch_dir("mapping_arrival") / "field.vdb";
  LeafFieldGridOptions o;
  o.voxel_size = 0.04;
  o.leaf_times = {0.0, 0.1, 0.25, 0.45, 0.7};
  const Stats stats = write_leaf_field_vdb(file, field, o);
  const openvdb::FloatGrid::Ptr param = read_float_grid(file, "leaf_parameter");
  const openvdb::FloatGrid::Ptr arrival = read_float_grid(file, "arrival_time");
  REQUIRE(param);
  REQUIRE(arrival);
  REQUIRE(double(arrival->activeVoxelCount()) == stats.counts.at("arrival_active_voxels"));
  // Active exactly where the leaf parameter is at most that of the last leaf, with the mapped value.
  long expected = 0;
  const auto acc = arrival->getConstAccessor();
  for (auto it = param->cbeginValueOn(); it; ++it) {
    const double t = arrival_time(*it, o.leaf_times);
    REQUIRE(acc.isValueOn(it.getCoord()) == !std::isnan(t));
    if (std::isnan(t)) continue;
    ++expected;
    // Float storage of the field (6e-8 relative).
    REQUIRE(acc.getValue(it.getCoord()) == Approx(t).margin(1e-6));
  }
  REQUIRE(expected == long(arrival->activeVoxelCount()));
  REQUIRE(expected > 1000);
  REQUIRE(expected < long(param->activeVoxelCount()));  // the inside of the last leaf is left out
  o.leaf_times = {0.0, 0.2, 0.1, 0.3, 0.4};
  REQUIRE_THROWS_AS(write_leaf_field_vdb(file, field, o), UsageError);
  o.leaf_times = {0.0, 0.1};
  REQUIRE_THROWS_AS(write_leaf_field_vdb(file, field, o), UsageError);
}
