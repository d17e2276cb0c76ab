#pragma once
// Volumetric maps between two shapes through their foliations (paper, Section 4.2). Two inputs with the same
// connectivity are foliated with the same options; their same-triangulation leaves, resampled to the same
// enclosed-volume fractions, are matched by index. Consecutive leaves bound a layer of prisms (triangle f on
// leaf k, the same triangle on leaf k+1); the last leaf bounds a cone of tetrahedra to the injection point.
// A point is located in a prism (its leaf parameter k + t and barycentric coordinates) and the same coordinates
// are evaluated in the other shape. Leaf vertices map exactly onto their counterparts.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "foliate/mapping/same_triangulation.hpp"

namespace foliate {

/// Where a point lies in a layered volume.
struct LeafCoordinates {
  /// Layer k < leaf_count - 1: between leaves k and k + 1; k = leaf_count - 1: inside the last leaf.
  int layer = -1;
  int face = -1;                      ///< the input's face index (all leaves share the faces)
  Vec3 barycentric = Vec3::Zero();    ///< on that face
  double t = 0.0;                     ///< 0 on leaf `layer`, 1 on the next leaf (the injection point for the last)
  double leaf_parameter() const { return layer + t; }
};

/// Same-triangulation leaves, outermost to innermost, prepared for point location.
class LayeredVolume {
 public:
  /// Every leaf must have the faces of leaves[0] (InvalidInput otherwise); `injection_point` inside the last.
  LayeredVolume(std::vector<SurfaceMesh> leaves_outer_to_inner, const Vec3& injection_point);
  ~LayeredVolume();
  LayeredVolume(LayeredVolume&&) noexcept;
  LayeredVolume& operator=(LayeredVolume&&) noexcept;

  int leaf_count() const;
  const std::vector<SurfaceMesh>& leaves() const;
  const Vec3& injection_point() const;

  /// The coordinates of `p`, or nullopt with `reason` set to "outside" (not inside leaf 0) or "not_covered"
  /// (inside, but in no prism: a layer whose projected leaves fold leaves gaps). `ambiguous` (optional) is set
  /// when `p` lies strictly inside more than one prism (a folded layer); the one of the smallest leaf parameter
  /// (layer + t) is returned, where the front passes `p` first.
  std::optional<LeafCoordinates> locate(const Vec3& p, std::string* reason = nullptr,
                                        bool* ambiguous = nullptr) const;
  /// The point at `c` (which may come from another volume with the same faces and leaf count).
  Vec3 evaluate(const LeafCoordinates& c) const;
  /// Inside leaf 0.
  bool inside(const Vec3& p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The two matched layered volumes of a map A -> B.
struct VolumeMap {
  LayeredVolume a, b;
  std::vector<double> fractions;  ///< enclosed-volume fraction of each matched leaf (1 first)
};

/// Resamples both same-triangulation foliations to `leaves` leaves at the same evenly spaced volume fractions,
/// from 1 down to the larger of the two last fractions, and prepares them. InvalidInput when the two have
/// different faces or when a foliation has no leaf strictly inside its input; UsageError for leaves < 2.
VolumeMap make_volume_map(const SameTriangulation& a, const Vec3& injection_a, const SameTriangulation& b,
                          const Vec3& injection_b, int leaves);

struct MapResult {
  std::vector<Vec3> points;                  ///< mapped points; NaN where undefined
  std::vector<double> leaf_parameter;        ///< in A; NaN where undefined
  std::vector<std::string> undefined_reason; ///< empty where defined
  std::map<std::string, int> undefined;      ///< count per reason
  int ambiguous = 0;       ///< defined, but inside several prisms of A (folded layer)
  int outside_target = 0;  ///< defined, but the image is not inside B's leaf 0 (folded layer in B)
};

/// Maps each point from `from` to `to` (same faces and leaf count: InvalidInput otherwise).
MapResult map_points(const LayeredVolume& from, const LayeredVolume& to, const std::vector<Vec3>& points);

}  // namespace foliate
