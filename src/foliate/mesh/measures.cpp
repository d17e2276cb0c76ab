#include "foliate/mesh/measures.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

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
    a += 0.5 * face_normal(mesh, f).norm();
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

int edge_connected_components(const SurfaceMesh& mesh) {
  // (edge, face) pairs sorted by edge: the faces of one edge are neighbours. Sorting beats a hash map on the
  // level set's leaves of 10^6 faces, whose report takes each step's genus and components.
  std::vector<std::pair<std::uint64_t, int>> edges;
  edges.reserve(3 * mesh.faces.size());
  for (int f = 0; f < int(mesh.faces.size()); ++f) {
    for (int k = 0; k < 3; ++k) edges.emplace_back(edge_key(mesh.faces[f][k], mesh.faces[f][(k + 1) % 3]), f);
  }
  std::sort(edges.begin(), edges.end());
  std::vector<int> parent(mesh.faces.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t i = 1; i < edges.size(); ++i) {
    if (edges[i].first == edges[i - 1].first) {
      parent[find_root(parent, edges[i].second)] = find_root(parent, edges[i - 1].second);
    }
  }
  int count = 0;
  for (int f = 0; f < int(parent.size()); ++f) count += find_root(parent, f) == f;
  return count;
}

int euler_characteristic(const SurfaceMesh& mesh) {
  std::vector<std::uint64_t> edges;
  edges.reserve(3 * mesh.faces.size());
  std::vector<char> used(mesh.vertices.size(), 0);
  for (const Face& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      used[f[k]] = 1;
      edges.push_back(edge_key(f[k], f[(k + 1) % 3]));
    }
  }
  std::sort(edges.begin(), edges.end());
  const long e = long(std::unique(edges.begin(), edges.end()) - edges.begin());
  const long v = std::count(used.begin(), used.end(), 1);
  return int(v - e + long(mesh.faces.size()));
}

int count_nonmanifold_edges(const SurfaceMesh& mesh) {
  // Each undirected edge of a closed, consistently oriented manifold appears once in each direction.
  std::unordered_map<std::uint64_t, int> balance;
  balance.reserve(mesh.faces.size() * 2);
  for (const Face& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const int a = f[k], b = f[(k + 1) % 3];
      balance[edge_key(a, b)] += a < b ? 1 : 1000;
    }
  }
  int bad = 0;
  for (const auto& [edge, code] : balance) bad += code != 1001;
  return bad;
}

int genus(const SurfaceMesh& mesh) {
  return (2 * connected_components(mesh) - euler_characteristic(mesh)) / 2;
}

std::vector<std::vector<int>> vertex_neighbours(const SurfaceMesh& mesh) {
  std::vector<std::vector<int>> nb(mesh.vertices.size());
  for (const Face& f : mesh.faces) {
    for (int i = 0; i < 3; ++i) {
      nb[f[i]].push_back(f[(i + 1) % 3]);
      nb[f[i]].push_back(f[(i + 2) % 3]);
    }
  }
  for (auto& n : nb) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  return nb;
}

std::vector<Vec3> vertex_normals(const SurfaceMesh& mesh) {
  std::vector<Vec3> n(mesh.vertices.size(), Vec3::Zero());
  for (const Face& f : mesh.faces) {
    // The cross product's length is twice the area: this weights by area.
    const Vec3 fn = face_normal(mesh, f);
    for (int k = 0; k < 3; ++k) n[f[k]] += fn;
  }
  for (Vec3& v : n) {
    const double len = v.norm();
    if (len > 0) v /= len;
  }
  return n;
}

std::vector<Vec3> max_vertex_normals(const SurfaceMesh& mesh) {
  std::vector<Vec3> n(mesh.vertices.size(), Vec3::Zero());
  for (const Face& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const Vec3 a = mesh.vertices[f[(k + 1) % 3]] - mesh.vertices[f[k]];
      const Vec3 b = mesh.vertices[f[(k + 2) % 3]] - mesh.vertices[f[k]];
      const double w = a.squaredNorm() * b.squaredNorm();
      if (w > 0) n[f[k]] += a.cross(b) / w;
    }
  }
  for (Vec3& v : n) {
    const double len = v.norm();
    if (len > 0) v /= len;
  }
  return n;
}

Vec3 phong_point(const SurfaceMesh& mesh, const std::vector<Vec3>& normals, const Face& face, const Vec3& b) {
  Vec3 p = Vec3::Zero();
  for (int k = 0; k < 3; ++k) p += b[k] * mesh.vertices[face[k]];
  Vec3 lift = Vec3::Zero();
  for (int k = 0; k < 3; ++k)
    lift += b[k] * (mesh.vertices[face[k]] - p).dot(normals[face[k]]) * normals[face[k]];
  return p + 0.5 * lift;
}

void grow_by_one_ring(std::vector<char>& region, const std::vector<std::vector<int>>& ring) {
  std::vector<char> grown = region;
  for (std::size_t v = 0; v < region.size(); ++v) {
    if (region[v]) {
      for (int w : ring[v]) grown[w] = 1;
    }
  }
  region.swap(grown);
}

std::vector<Vec3> offset_directions(const SurfaceMesh& m, std::vector<char>& fold) {
  std::vector<Vec3> dir = vertex_normals(m);
  fold.assign(dir.size(), 0);
  std::vector<std::vector<Vec3>> incident(m.vertices.size());
  for (const Face& f : m.faces) {
    // A zero-area face has no normal (NaN), which every comparison below ignores.
    const Vec3 n = face_normal(m, f).normalized();
    for (int v : f) incident[v].push_back(n);
  }
  for (size_t v = 0; v < dir.size(); ++v) {
    for (int it = 0; it < 32; ++it) {
      const Vec3* worst = nullptr;
      double low = 0.2;
      for (const Vec3& n : incident[v]) {
        if (n.dot(dir[v]) < low) {
          low = n.dot(dir[v]);
          worst = &n;
        }
      }
      if (!worst) break;
      dir[v] = (dir[v] + 0.5 * *worst).normalized();
    }
    for (const Vec3& n : incident[v]) fold[v] |= n.dot(dir[v]) <= 0;
  }
  return dir;
}

int flatten_folds(SurfaceMesh& mesh) {
  const std::vector<std::vector<int>> ring = vertex_neighbours(mesh);
  const std::vector<Vec3> given = mesh.vertices;
  std::vector<double> max_move(mesh.vertices.size(), 0);  // the longest edge at each vertex as given
  for (std::size_t v = 0; v < ring.size(); ++v) {
    for (int w : ring[v]) max_move[v] = std::max(max_move[v], (given[w] - given[v]).norm());
  }
  std::vector<char> fold;
  const auto centroid = [&](std::size_t v) {
    Vec3 c = Vec3::Zero();
    for (int w : ring[v]) c += mesh.vertices[w];
    return Vec3(c / double(std::max<std::size_t>(ring[v].size(), 1)));
  };
  for (int round = 0; round < 16; ++round) {
    offset_directions(mesh, fold);
    std::vector<char> at_centroid(fold.size(), 0);
    for (std::size_t v = 0; v < fold.size(); ++v) {
      at_centroid[v] = fold[v] && (centroid(v) - mesh.vertices[v]).norm() <= 1e-6 * max_move[v];
    }
    grow_by_one_ring(at_centroid, ring);
    int moved = 0;
    for (std::size_t v = 0; v < fold.size(); ++v) {
      if (!(fold[v] || at_centroid[v]) || ring[v].empty()) continue;
      const Vec3 c = centroid(v);
      if (c == mesh.vertices[v] || !((c - given[v]).norm() <= max_move[v])) continue;
      mesh.vertices[v] = c;
      ++moved;
    }
    if (moved == 0) break;
  }
  offset_directions(mesh, fold);
  return int(std::count(fold.begin(), fold.end(), 1));
}

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, Vec3* barycentric) {
  Vec3 ignored;
  Vec3& bary = barycentric ? *barycentric : ignored;
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) {
    bary = Vec3(1, 0, 0);
    return a;
  }
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) {
    bary = Vec3(0, 1, 0);
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    bary = Vec3(1 - v, v, 0);
    return a + v * ab;
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) {
    bary = Vec3(0, 0, 1);
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    bary = Vec3(1 - w, 0, w);
    return a + w * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    bary = Vec3(0, 1 - w, w);
    return b + w * (c - b);
  }
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) {
    // Degenerate triangle: the closest point of its three edges.
    const Vec3* corner[3] = {&a, &b, &c};
    Vec3 best = a;
    bary = Vec3(1, 0, 0);
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3;
      const Vec3 d = *corner[j] - *corner[i];
      const double len2 = d.squaredNorm();
      const double t = len2 > 0 ? std::clamp((p - *corner[i]).dot(d) / len2, 0.0, 1.0) : 0.0;
      const Vec3 q = *corner[i] + t * d;
      if ((q - p).squaredNorm() < (best - p).squaredNorm()) {
        best = q;
        bary = Vec3::Zero();
        bary[i] = 1 - t;
        bary[j] = t;
      }
    }
    return best;
  }
  const double v = vb / denom, w = vc / denom;
  bary = Vec3(1 - v - w, v, w);
  return a + ab * v + ac * w;
}

void flip_orientation(SurfaceMesh& mesh) {
  for (Face& f : mesh.faces) std::swap(f[1], f[2]);
}

}  // namespace foliate
