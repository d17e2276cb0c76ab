#pragma once
// Geometric and topological measures of closed triangle meshes.
#include <limits>

#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

struct BoundingBox {
  Vec3 min = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 max = Vec3::Constant(-std::numeric_limits<double>::infinity());
  double diagonal() const { return (max - min).norm(); }
  bool contains(const Vec3& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

BoundingBox bounding_box(const SurfaceMesh& mesh);

/// Signed enclosed volume by the divergence theorem (sum of signed tets to the origin);
/// positive for a closed, outward-oriented mesh.
double enclosed_volume(const SurfaceMesh& mesh);

double surface_area(const SurfaceMesh& mesh);

double mean_edge_length(const SurfaceMesh& mesh);

/// Number of connected components of the face graph (faces sharing a vertex are connected).
int connected_components(const SurfaceMesh& mesh);

/// Number of pieces when only faces sharing an edge are connected: two sheets that touch at a vertex count
/// twice, as a surface should (and as CGAL's connected_components on a mesh read from the file counts).
int edge_connected_components(const SurfaceMesh& mesh);

/// V - E + F, counting each undirected edge once.
int euler_characteristic(const SurfaceMesh& mesh);

/// Edges not used exactly once in each direction: 0 for a closed, consistently oriented manifold mesh.
int count_nonmanifold_edges(const SurfaceMesh& mesh);

/// Total genus of a closed orientable mesh: (2 * components - chi) / 2.
int genus(const SurfaceMesh& mesh);

/// The one-ring of every vertex: the vertices it shares a face with, sorted, without repeats.
std::vector<std::vector<int>> vertex_neighbours(const SurfaceMesh& mesh);

/// Adds to `region` (a flag per vertex) every vertex of `ring` (vertex_neighbours) of one of its vertices.
void grow_by_one_ring(std::vector<char>& region, const std::vector<std::vector<int>>& ring);

/// (b - a) x (c - a) of the face (a, b, c): its normal, with length twice its area (zero when degenerate).
inline Vec3 face_normal(const SurfaceMesh& mesh, const Face& f) {
  return (mesh.vertices[f[1]] - mesh.vertices[f[0]]).cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]);
}

/// Area-weighted unit normal per vertex (zero for isolated vertices).
std::vector<Vec3> vertex_normals(const SurfaceMesh& mesh);

/// Unit normal per vertex with Max's weights (each corner's cross product over the product of its edges'
/// squared lengths): exact for vertices on a sphere, where area weights err to first order in the edge
/// length.
std::vector<Vec3> max_vertex_normals(const SurfaceMesh& mesh);

/// The smooth surface through a mesh's vertices above the point p of a face with barycentric coordinates b:
/// Phong's projection onto the corners' tangent planes with shape factor 1/2, p + 1/2 sum_k b_k ((v_k - p) .
/// n_k) n_k, which recovers a smooth surface's height over the face to third order in the edge length (the
/// flat face is off by its sagitta). `normals` from max_vertex_normals().
Vec3 phong_point(const SurfaceMesh& mesh, const std::vector<Vec3>& normals, const Face& face, const Vec3& b);

/// Per vertex, a unit outward direction that makes a positive angle with the normal of every incident face
/// where one exists: the area-weighted normal, tilted towards the worst face (at a sharp crease the
/// area-weighted normal points against some faces: hand.off has 22 such faces). Moving the vertices against
/// these directions by a small distance gives an offset inside the mesh. `fold` marks the vertices where no
/// such direction was found (a turned-over triangle pair: validate's folded edges).
std::vector<Vec3> offset_directions(const SurfaceMesh& mesh, std::vector<char>& fold);

/// Moves the vertices that offset_directions marks as folds (a flap turned over into the solid) to the
/// centroid of their one-ring, round after round (at most 16) while any is left; a fold vertex already at its
/// centroid brings its ring along (the fold is wider than one vertex: dino.off). No vertex ends further from
/// where it started than its longest edge. Returns the number of fold vertices left.
int flatten_folds(SurfaceMesh& mesh);

/// Closest point to p on the triangle (a, b, c) by Voronoi regions (Ericson, Real-Time Collision Detection,
/// 5.1.5); a degenerate triangle gives the closest point of its edges. `barycentric`, when given, receives the
/// point's barycentric coordinates with respect to (a, b, c).
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                               Vec3* barycentric = nullptr);

/// Reverses the orientation of every face.
void flip_orientation(SurfaceMesh& mesh);

}  // namespace foliate
