#include "foliate/mesh/measures.hpp"

#include <algorithm>
#include <numeric>
#include <unordered_set>

namespace foliate {
namespace {

std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
}

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

BoundingBox bounding_box(const SurfaceMesh& mesh) {
  BoundingBox box;
  for (const Vec3& p : mesh.vertices) {
    box.min = box.min.cwiseMin(p);
    box.max = box.max.cwiseMax(p);
  }
  return box;
}

double enclosed_volume(const SurfaceMesh& mesh) {
  // Shift to the first vertex: signed tets to a nearby point lose less precision than to the origin.
  if (mesh.vertices.empty()) return 0.0;
  const Vec3 o = mesh.vertices.front();
  double six_v = 0.0;
  for (const Face& f : mesh.faces) {
    const Vec3 a = mesh.vertices[f[0]] - o, b = mesh.vertices[f[1]] - o, c = mesh.vertices[f[2]] - o;
    six_v += a.dot(b.cross(c));
  }
  return six_v / 6.0;
}

double surface_area(const SurfaceMesh& mesh) {
  double a = 0.0;
  for (const Face& f : mesh.faces) {
    a += 0.5 * (mesh.vertices[f[1]] - mesh.vertices[f[0]]).cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]).norm();
  }
  return a;
}

double mean_edge_length(const SurfaceMesh& mesh) {
  if (mesh.faces.empty()) return 0.0;
  double sum = 0.0;
  for (const Face& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) sum += (mesh.vertices[f[k]] - mesh.vertices[f[(k + 1) % 3]]).norm();
  }
  return sum / (3.0 * mesh.faces.size());
}

int connected_components(const SurfaceMesh& mesh) {
  std::vector<int> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<char> used(mesh.vertices.size(), 0);
  for (const Face& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) used[f[k]] = 1;
    const int r0 = find_root(parent, f[0]);
    for (int k = 1; k < 3; ++k) parent[find_root(parent, f[k])] = r0;
  }
  int count = 0;
  for (std::size_t i = 0; i < parent.size(); ++i) {
    if (used[i] && find_root(parent, int(i)) == int(i)) ++count;
  }
  return count;
}

int euler_characteristic(const SurfaceMesh& mesh) {
  std::unordered_set<std::uint64_t> edges;
  edges.reserve(mesh.faces.size() * 2);
  std::vector<char> used(mesh.vertices.size(), 0);
  for (const Face& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      used[f[k]] = 1;
      edges.insert(edge_key(f[k], f[(k + 1) % 3]));
    }
  }
  const long v = std::count(used.begin(), used.end(), 1);
  return int(v - long(edges.size()) + long(mesh.faces.size()));
}

int genus(const SurfaceMesh& mesh) {
  return (2 * connected_components(mesh) - euler_characteristic(mesh)) / 2;
}

std::vector<Vec3> vertex_normals(const SurfaceMesh& mesh) {
  std::vector<Vec3> n(mesh.vertices.size(), Vec3::Zero());
  for (const Face& f : mesh.faces) {
    // The cross product's length is twice the area: this weights by area.
    const Vec3 fn = (mesh.vertices[f[1]] - mesh.vertices[f[0]]).cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]);
    for (int k = 0; k < 3; ++k) n[f[k]] += fn;
  }
  for (Vec3& v : n) {
    const double len = v.norm();
    if (len > 0) v /= len;
  }
  return n;
}

void flip_orientation(SurfaceMesh& mesh) {
  for (Face& f : mesh.faces) std::swap(f[1], f[2]);
}

}  // namespace foliate
