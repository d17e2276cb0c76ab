#pragma once
// Pieces shared by validation's checks (validate.cpp) and its repairs (repair.cpp). Each repair returns or
// records what it changed, so the report can say it (docs/input.md, "Validation").
#include <array>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "foliate/core/errors.hpp"
#include "foliate/input/validate.hpp"
#include "foliate/mesh/measures.hpp"

namespace foliate::detail {

inline std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
}

inline std::string point_str(const Vec3& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.9g, %.9g, %.9g)", p.x(), p.y(), p.z());
  return buf;
}

inline std::string num_str(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

[[noreturn]] inline void reject(const std::string& what) { throw InvalidInput("invalid mesh: " + what); }

inline double twice_area(const SurfaceMesh& m, const Face& f) {
  return face_normal(m, f).norm();
}

/// Edge and vertex neighbourhoods of a face list. Half-edge h = 3 f + k runs from f[k] to f[(k + 1) % 3].
struct Topology {
  long boundary_edges = 0;
  long nonmanifold_edges = 0;
  long nonmanifold_vertices = 0;
  int boundary_example[2] = {-1, -1};
  int nonmanifold_example[2] = {-1, -1};
  int nonmanifold_example_faces = 0;
  int nonmanifold_vertex_example = -1;
  std::vector<int> opposite;  ///< the other half-edge of an edge with exactly two faces, else -1

  bool manifold() const { return nonmanifold_edges == 0 && nonmanifold_vertices == 0; }
};

/// Half-edge pairing, boundary and non-manifold counts with an example of each.
Topology analyze(const SurfaceMesh& mesh);

/// Per-corner texture indices (TextureCoords::face) kept parallel to the faces, or null.
using CornerUv = std::vector<std::array<int, 3>>;

inline void flip_face(SurfaceMesh& mesh, CornerUv* uv, std::size_t f) {
  std::swap(mesh.faces[f][1], mesh.faces[f][2]);
  if (uv) std::swap((*uv)[f][1], (*uv)[f][2]);
}

// Repairs (repair.cpp), in the order validate() applies them.

/// Drops faces with a repeated vertex and repeated copies of a face (same corners in the same cyclic order).
void clean_faces(std::vector<Face>& faces, CornerUv* uv, int& repeated_vertex, int& duplicates);
/// Removes vertices no face uses; returns how many.
int remove_unused_vertices(SurfaceMesh& mesh);
/// Merges vertices at exactly the same position when the merged mesh stays manifold.
void merge_duplicate_positions(SurfaceMesh& mesh, CornerUv* uv, ValidationReport& report);
/// Makes each component's orientation consistent; returns the number of components (InvalidInput when a
/// component is not orientable).
int orient_consistently(SurfaceMesh& mesh, CornerUv* uv, const Topology& t, std::vector<int>& component,
                        ValidationReport& report);
/// Outer shells outward, cavity walls inward.
void orient_outward(SurfaceMesh& mesh, CornerUv* uv, const std::vector<int>& component, int components,
                    ValidationReport& report);
/// Collapses needles and flips caps below `min_twice_area`; returns the faces still degenerate.
int remove_degenerate_faces(SurfaceMesh& mesh, CornerUv* uv, double min_twice_area);
/// ValidationOptions::flatten_folds: flattens flaps folded into the solid, or leaves the mesh as given
/// with a warning when that would change the volume or make faces intersect.
void flatten_input_folds(SurfaceMesh& mesh, const ValidationOptions& options, double diagonal,
                         ValidationReport& report);

}  // namespace foliate::detail
