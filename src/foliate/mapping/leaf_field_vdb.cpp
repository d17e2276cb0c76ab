// The OpenVDB writer of the foliation field, apart so only this file pulls in OpenVDB.
#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

#include "foliate/core/atomic_file.hpp"
#include "foliate/core/errors.hpp"
#include "foliate/mapping/leaf_field.hpp"
#include "foliate/mesh/measures.hpp"

namespace foliate {

Stats write_leaf_field_vdb(const std::filesystem::path& vdb, const LeafField& field,
                           const LeafFieldGridOptions& options) {
  Stats stats;
  ScopedTimer timer(stats, "field_grid");
  const BoundingBox box = bounding_box(field.leaves().front());
  const double h = options.voxel_size * box.diagonal();
  if (!(options.voxel_size > 0) || !(h > 0)) throw UsageError("leaf field grid: voxel size must be > 0");
  // Voxel centres sit at integer index coordinates (world = index * h): cover the box with a one-voxel margin.
  const Eigen::Vector3i lo = (box.min / h).array().floor().cast<int>() - 1;
  const Eigen::Vector3i hi = (box.max / h).array().ceil().cast<int>() + 1;
  const Eigen::Vector3i dim = hi - lo + Eigen::Vector3i::Ones();
  if (double(dim.x()) * dim.y() * dim.z() > options.max_voxels) {
    throw UsageError("leaf field grid: " + std::to_string(dim.x()) + "x" + std::to_string(dim.y()) + "x" +
                     std::to_string(dim.z()) + " voxels exceed the limit; use a larger voxel size");
  }
  const std::vector<double>& times = options.leaf_times;
  if (!times.empty()) {
    if (int(times.size()) != field.leaf_count()) {
      throw UsageError("leaf field grid: " + std::to_string(times.size()) + " leaf times for " +
                       std::to_string(field.leaf_count()) + " leaves");
    }
    for (std::size_t k = 1; k < times.size(); ++k) {
      if (!(times[k] >= times[k - 1])) throw UsageError("leaf field grid: the leaf times decrease");
    }
  }
  openvdb::initialize();
  openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(-1.0f);
  grid->setName("leaf_parameter");
  grid->setTransform(openvdb::math::Transform::createLinearTransform(h));
  grid->insertMeta("leaf_count", openvdb::Int32Metadata(field.leaf_count()));
  const Vec3& c = field.injection_point();
  grid->insertMeta("injection_point", openvdb::Vec3DMetadata(openvdb::Vec3d(c.x(), c.y(), c.z())));
  openvdb::FloatGrid::Ptr arrival = openvdb::FloatGrid::create(-1.0f);
  arrival->setName("arrival_time");
  arrival->setTransform(grid->transformPtr());
  auto acc = grid->getAccessor();
  auto arrival_acc = arrival->getAccessor();
  long arrived = 0;
  std::vector<float> slice(size_t(dim.x()) * dim.y());
  long active = 0;
  for (int k = lo.z(); k <= hi.z(); ++k) {
    // One z slice at a time: rows in parallel, insertion serial (accessors are not thread-safe).
    tbb::parallel_for(tbb::blocked_range<int>(0, dim.y()), [&](const tbb::blocked_range<int>& r) {
      for (int j = r.begin(); j < r.end(); ++j) {
        for (int i = 0; i < dim.x(); ++i) {
          const Vec3 p = Vec3(lo.x() + i, lo.y() + j, k) * h;
          slice[size_t(j) * dim.x() + i] = float(field.leaf_parameter(p));
        }
      }
    });
    for (int j = 0; j < dim.y(); ++j) {
      for (int i = 0; i < dim.x(); ++i) {
        const float v = slice[size_t(j) * dim.x() + i];
        if (std::isnan(v)) continue;
        const openvdb::Coord ijk(lo.x() + i, lo.y() + j, k);
        acc.setValue(ijk, v);
        ++active;
        if (times.empty()) continue;
        const double t = arrival_time(v, times);
        if (std::isnan(t)) continue;
        arrival_acc.setValue(ijk, float(t));
        ++arrived;
      }
    }
  }
  stats.add_count("field_active_voxels", double(active));
  openvdb::GridPtrVec grids{grid};
  if (!times.empty()) {
    stats.add_count("arrival_active_voxels", double(arrived));
    grids.push_back(arrival);
  }
  write_file_atomically(vdb, [&](std::ostream& out) { openvdb::io::Stream(out).write(grids); });
  return stats;
}

}  // namespace foliate
