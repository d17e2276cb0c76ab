#pragma once
// The foliation field: a scalar on the interior of the input whose level sets are the leaves. It needs no
// common triangulation, so it works on the leaves of either backend as they come.
#include <filesystem>
#include <memory>
#include <vector>

#include "foliate/core/stats.hpp"
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

/// Leaf parameter: 0 on leaf 0 (the input), k on leaf k, n - 1 on the last leaf and n at the injection point;
/// NaN outside leaf 0. Between leaves k and k + 1 it is k + d_k / (d_k + d_{k+1}) with d the distance to each
/// leaf: continuous, and strictly monotone along a ray from the injection point when the leaves are star-shaped
/// about it and the shell is thin against the leaves' curvature. Inside the last leaf (a near-sphere about the
/// injection point) it is n - |p - c| / R with R the distance from c to the last leaf along the ray through p.
class LeafField {
 public:
  /// Leaves outermost to innermost (each closed; any triangulation), nested, the injection point inside the
  /// last. InvalidInput for no leaf or an empty one.
  LeafField(std::vector<SurfaceMesh> leaves_outer_to_inner, const Vec3& injection_point);
  ~LeafField();
  LeafField(LeafField&&) noexcept;
  LeafField& operator=(LeafField&&) noexcept;

  double leaf_parameter(const Vec3& p) const;
  /// The leaf k whose shell (between k and k + 1, or inside the last) contains p; -1 outside leaf 0.
  int shell(const Vec3& p) const;
  int leaf_count() const;
  const std::vector<SurfaceMesh>& leaves() const;
  const Vec3& injection_point() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The flow time at which the front passed a point of leaf parameter `t` (LeafField::leaf_parameter), from
/// the time of each leaf (`leaf_times[k]` of leaf k, non-decreasing): exact on the leaves, linear in the leaf
/// parameter between them. NaN outside leaf 0 and inside the last leaf, which the front had not yet passed
/// when the run ended (it reaches the injection point only as the time goes to infinity).
double arrival_time(double t, const std::vector<double>& leaf_times);

struct LeafFieldGridOptions {
  /// Voxel edge, relative to the bounding-box diagonal of leaf 0.
  double voxel_size = 0.01;
  /// Refuse grids with more voxels than this in the bounding box (UsageError): 0.01 gives about 3e5.
  double max_voxels = 5e7;
  /// The flow time of each leaf (Leaf::time, the sum of dtau; one per leaf, non-decreasing): when given, a second
  /// grid "arrival_time" holds arrival_time() at the same voxels (those inside the last leaf inactive).
  std::vector<double> leaf_times;
};

/// Samples the field at the voxel centres of a grid covering leaf 0 and writes it as an OpenVDB FloatGrid named
/// "leaf_parameter" (world coordinates = the input's; active voxels inside leaf 0, background -1). The grid's
/// metadata hold the leaf count and the injection point. With `options.leaf_times` the file also holds the
/// grid "arrival_time" (background -1). UsageError when leaf_times has the wrong size or decreases; OutputError
/// when the file cannot be written. Returns the active voxel counts in `stats.counts["field_active_voxels"]`
/// and `stats.counts["arrival_active_voxels"]`.
Stats write_leaf_field_vdb(const std::filesystem::path& vdb, const LeafField& field,
                           const LeafFieldGridOptions& options = {});

}  // namespace foliate
