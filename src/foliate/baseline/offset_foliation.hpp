#pragma once
// The naive foliation a user would try first, as a baseline for the flow (issue 22, docs/benchmarks.md):
// nested inward offsets of the input, one per target enclosed-volume fraction, from a signed distance grid
// (OpenVDB meshToSignedDistanceField) and its level sets at negative iso values (volumeToMesh). Offsets
// crease and split instead of becoming round; the benchmark harness measures how much, and what they cost.
#include <vector>

#include "foliate/core/progress.hpp"
#include "foliate/core/stats.hpp"
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

struct OffsetFoliationOptions {
  /// Voxels across the input's largest bounding-box extent: 128, the grid the level-set backend starts its flow
  /// on (LevelSetOptions::original_resolution), so the baseline resolves the input as finely as the flow does.
  int resolution = 128;
};

/// One offset surface: the grid's level set {phi = iso}, phi the signed distance to the input (negative inside).
struct OffsetLeaf {
  double target_fraction = 0.0;  ///< the enclosed-volume fraction asked for
  double iso = 0.0;              ///< the offset distance, negative (inside), in the input's units
  double volume = 0.0;           ///< enclosed by `mesh`
  double volume_fraction = 0.0;  ///< volume over the input's enclosed volume
  int components = 0;            ///< edge-connected pieces (mesh/measures.hpp)
  int genus = 0;
  int nonmanifold_edges = 0;     ///< edges not shared by exactly two faces in opposite directions (0: closed)
  SurfaceMesh mesh;              ///< outward-oriented, in the input's coordinates
};

struct OffsetFoliation {
  double voxel_size = 0.0;
  double input_volume = 0.0;      ///< enclosed by the input mesh
  std::vector<OffsetLeaf> leaves;  ///< in the order of the fractions given
  /// Seconds of "grid_build" (the signed distance grid), "iso_search" (bisection of every iso value) and
  /// "extraction" (volumeToMesh, the Newton steps and the leaf's measures); counts "interior_voxels" and
  /// "newton_steps" (extractions after each leaf's first).
  Stats stats;
  double total_s = 0.0;           ///< wall time of the whole call
};

/// Offsets of the closed, outward-oriented `input` whose enclosed volumes are `fractions` (each in (0, 1)) of
/// the input's. Each iso value is found by bisection on the grid's inside volume, the voxels counted by the
/// part of them below the iso value (linear in phi across a voxel), as a fraction of the same count at iso 0,
/// then refined by up to 4 Newton steps on the extracted mesh's volume until it is within 0.1 % of the target;
/// the leaf's volume_fraction is the extracted mesh's. Throws
/// UsageError for a fraction outside (0, 1) or a resolution below 8, InvalidInput for an empty input or one
/// that encloses no volume, SolverError when a fraction is too small for the grid to resolve (the offset
/// vanishes), Interrupted when `interrupter` asks to stop (polled by the grid build and between leaves).
OffsetFoliation offset_foliation(const SurfaceMesh& input, const std::vector<double>& fractions,
                                 const OffsetFoliationOptions& options, Interrupter& interrupter);

}  // namespace foliate
