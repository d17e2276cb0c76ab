#include "foliate/baseline/offset_foliation.hpp"

#include <openvdb/openvdb.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "foliate/core/errors.hpp"
#include "foliate/levelset/detail/domain.hpp"
#include "foliate/mesh/measures.hpp"

namespace foliate {
namespace {

/// The grid's values below half a voxel (the only ones that count for iso <= 0), sorted, so that the inside
/// volume at any iso value is a binary search plus the few voxels the level set crosses.
class InsideVolume {
 public:
  InsideVolume(const openvdb::FloatGrid& grid, double h) : h_(h) {
    for (auto it = grid.tree().cbeginValueOn(); it; ++it) {
      if (*it >= 0.5 * h) continue;
      // Tiles (none in practice) stand for all their voxels.
      values_.insert(values_.end(), it.isVoxelValue() ? 1 : std::size_t(it.getVoxelCount()), *it);
    }
    std::sort(values_.begin(), values_.end());
  }

  std::size_t size() const { return values_.size(); }
  double min_value() const { return values_.empty() ? 0.0 : values_.front(); }

  /// In voxels: each voxel counts by the part of it below `iso`, 0.5 - (phi - iso) / h clamped to [0, 1], which
  /// is exact for a plane along the grid axes and makes the volume continuous and monotone in `iso`.
  double operator()(double iso) const {
    const auto lo = std::lower_bound(values_.begin(), values_.end(), float(iso - 0.5 * h_));
    const auto hi = std::upper_bound(lo, values_.end(), float(iso + 0.5 * h_));
    double v = double(lo - values_.begin());
    for (auto it = lo; it != hi; ++it) v += std::clamp(0.5 - (double(*it) - iso) / h_, 0.0, 1.0);
    return v;
  }

 private:
  double h_;
  std::vector<float> values_;
};

// Adaptivity 0: one vertex per crossed voxel, the finest mesh volumeToMesh gives.
SurfaceMesh extract(const openvdb::FloatGrid& grid, double iso) { return detail::volume_to_mesh(grid, iso, 0.0); }

/// Extractions after the first, per leaf, and the relative volume error at which they stop.
constexpr int kNewtonSteps = 4;
constexpr double kVolumeTolerance = 1e-3;

}  // namespace

OffsetFoliation offset_foliation(const SurfaceMesh& input, const std::vector<double>& fractions,
                                 const OffsetFoliationOptions& options, Interrupter& interrupter) {
  const auto begin = std::chrono::steady_clock::now();
  if (options.resolution < 8) throw UsageError("offset baseline: resolution must be at least 8");
  for (double f : fractions) {
    if (!(f > 0.0 && f < 1.0)) {
      throw UsageError("offset baseline: volume fraction " + std::to_string(f) + " is not in (0, 1)");
    }
  }
  if (input.empty()) throw InvalidInput("offset baseline: the input mesh is empty");
  OffsetFoliation out;
  out.input_volume = enclosed_volume(input);
  if (!(out.input_volume > 0.0)) throw InvalidInput("offset baseline: the input encloses no volume");
  const BoundingBox box = bounding_box(input);
  const double h = (box.max - box.min).maxCoeff() / options.resolution;
  out.voxel_size = h;

  openvdb::initialize();
  openvdb::FloatGrid::Ptr grid;
  {
    ScopedTimer timer(out.stats, "grid_build");
    // The deep offsets need the distance everywhere inside: an interior band as wide as the input (in voxels).
    detail::VdbInterrupter vdb(interrupter);
    grid = detail::mesh_to_sdf(input, h, 3.0, options.resolution + 2, vdb);
    check_interrupt(interrupter, "offset baseline grid build");
  }

  const InsideVolume inside(*grid, h);
  out.stats.add_count("interior_voxels", double(inside.size()));
  const double full = inside(0.0);
  if (!(full > 0.0)) throw SolverError("offset baseline: the grid has no voxel inside the input");
  for (double f : fractions) {
    check_interrupt(interrupter, "offset baseline");
    // The deepest voxel alone already holds more than the fraction: the offset would vanish on this grid.
    if (inside(inside.min_value()) >= f * full) {
      throw SolverError("offset baseline: volume fraction " + std::to_string(f) +
                        " is below what the grid resolves (voxel " + std::to_string(h) + "); raise the resolution");
    }
    OffsetLeaf leaf;
    leaf.target_fraction = f;
    {
      // The inside volume is continuous and nondecreasing in iso, so bisection finds the iso value of any
      // fraction it reaches; 1e-4 voxel is far below what the extraction resolves.
      ScopedTimer timer(out.stats, "iso_search");
      double lo = inside.min_value(), hi = 0.0;
      while (hi - lo > 1e-4 * h) {
        const double mid = 0.5 * (lo + hi);
        (inside(mid) < f * full ? lo : hi) = mid;
      }
      leaf.iso = hi;
    }
    ScopedTimer timer(out.stats, "extraction");
    leaf.mesh = extract(*grid, leaf.iso);
    // The voxel count is exact for planes only: on a thin tube or a blob a few voxels across the mesh's volume
    // is off by up to a few percent (knot1.off) or a factor 2 (eight.off at 1e-3). Newton steps on the mesh's
    // own volume (its derivative in iso is the area) close that; the best try is kept.
    const double target = f * out.input_volume;
    double volume = enclosed_volume(leaf.mesh);
    for (int k = 0; k < kNewtonSteps && std::abs(volume - target) > kVolumeTolerance * target; ++k) {
      check_interrupt(interrupter, "offset baseline");
      const double iso = std::clamp(leaf.iso + (target - volume) / surface_area(leaf.mesh), inside.min_value(), 0.0);
      SurfaceMesh m = extract(*grid, iso);
      const double v = enclosed_volume(m);
      if (m.empty() || std::abs(v - target) >= std::abs(volume - target)) break;
      leaf.iso = iso;
      leaf.mesh = std::move(m);
      volume = v;
      out.stats.add_count("newton_steps", 1);
    }
    leaf.volume = volume;
    leaf.volume_fraction = leaf.volume / out.input_volume;
    leaf.components = edge_connected_components(leaf.mesh);
    leaf.genus = genus(leaf.mesh);
    leaf.nonmanifold_edges = count_nonmanifold_edges(leaf.mesh);
    out.leaves.push_back(std::move(leaf));
  }
  out.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  return out;
}

}  // namespace foliate
