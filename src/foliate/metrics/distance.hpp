#pragma once
// Distances between two closed surfaces, for comparing leaves of the two backends.
#include "foliate/core/progress.hpp"
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

struct SurfaceDistance {
  double hausdorff = 0.0;  ///< symmetric: max over both directions of the max point-to-surface distance
  double mean = 0.0;       ///< symmetric: average of the two directed area-weighted mean distances
};

struct DistanceOptions {
  /// Sample points per unit area are chosen so each surface gets about this many samples (plus its vertices).
  int samples = 20000;
  /// Polled every few thousand distance queries (a dense level-set leaf takes seconds); a request to stop
  /// throws foliate::Interrupted. Null: never polled.
  Interrupter* interrupter = nullptr;
};

/// Sampled symmetric Hausdorff and mean distance between `a` and `b` (exact point-to-triangle distances
/// from samples on one surface to the other). Deterministic.
SurfaceDistance surface_distance(const SurfaceMesh& a, const SurfaceMesh& b, const DistanceOptions& options = {});

}  // namespace foliate
