#include <catch2/catch.hpp>
#include <openvdb/openvdb.h>

#include <cmath>
#include <random>

#include "foliate/mapping/leaf_field.hpp"
#include "foliate/mesh/measures.hpp"
#include "mapping_fixtures.hpp"
#include "test_support.hpp"

using namespace foliate;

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
  openvdb::initialize();
  openvdb::io::File in(file.string());
  in.open();
  openvdb::FloatGrid::Ptr grid = openvdb::gridPtrCast<openvdb::FloatGrid>(in.readGrid("leaf_parameter"));
  in.close();
  REQUIRE(grid);
  REQUIRE(grid->metaValue<int>("leaf_count") == 5);
  REQUIRE(double(grid->activeVoxelCount()) == stats.counts.at("field_active_voxels"));
  // Every active voxel holds the field at its centre; the active count is the voxel centres inside the input.
  const double h = grid->voxelSize()[0];
  REQUIRE(h == Approx(0.04 * bounding_box(input).diagonal()));
  const double box_volume = enclosed_volume(input) / (h * h * h);
  REQUIRE(double(grid->activeVoxelCount()) == Approx(box_volume).epsilon(0.05));
  int checked = 0;
  for (auto it = grid->cbeginValueOn(); it; ++it) {
    const openvdb::Vec3d w = grid->indexToWorld(it.getCoord());
    REQUIRE(*it == float(field.leaf_parameter(Vec3(w.x(), w.y(), w.z()))));
    ++checked;
  }
  REQUIRE(checked > 1000);
}
