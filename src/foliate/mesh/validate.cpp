#include "foliate/mesh/validate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <queue>

#include "foliate/core/errors.hpp"
#include "foliate/mesh/detail/self_intersections.hpp"
#include "foliate/mesh/detail/winding_number.hpp"

namespace foliate {
namespace {

std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
}

std::string point_str(const Vec3& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.9g, %.9g, %.9g)", p.x(), p.y(), p.z());
  return buf;
}

std::string num_str(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

[[noreturn]] void reject(const std::string& what) { throw InvalidInput("invalid mesh: " + what); }

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

double twice_area(const SurfaceMesh& m, const Face& f) {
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

Topology analyze(const SurfaceMesh& mesh) {
  const int nf = int(mesh.faces.size());
  Topology t;
  std::vector<std::pair<std::uint64_t, int>> he(3 * std::size_t(nf));
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k)
      he[3 * f + k] = {edge_key(mesh.faces[f][k], mesh.faces[f][(k + 1) % 3]), 3 * f + k};
  }
  std::sort(he.begin(), he.end());
  t.opposite.assign(he.size(), -1);
  for (std::size_t i = 0; i < he.size();) {
    std::size_t j = i;
    while (j < he.size() && he[j].first == he[i].first) ++j;
    const int a = int(he[i].first >> 32), b = int(he[i].first & 0xffffffffu);
    if (j - i == 1) {
      if (t.boundary_edges++ == 0) t.boundary_example[0] = a, t.boundary_example[1] = b;
    } else if (j - i == 2) {
      t.opposite[he[i].second] = he[i + 1].second;
      t.opposite[he[i + 1].second] = he[i].second;
    } else if (t.nonmanifold_edges++ == 0) {
      t.nonmanifold_example[0] = a, t.nonmanifold_example[1] = b;
      t.nonmanifold_example_faces = int(j - i);
    }
    i = j;
  }
  // A vertex is manifold when its corners form one fan: join the corners of a vertex across every
  // two-face edge, then count the groups per vertex.
  std::vector<int> parent(he.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto corner_of = [&](int f, int v) {
    for (int k = 0; k < 3; ++k) {
      if (mesh.faces[f][k] == v) return 3 * f + k;
    }
    return -1;
  };
  for (int h = 0; h < 3 * nf; ++h) {
    const int g = t.opposite[h];
    if (g < h) continue;
    const int f = h / 3, k = h % 3;
    for (int v : {mesh.faces[f][k], mesh.faces[f][(k + 1) % 3]}) {
      parent[find_root(parent, corner_of(f, v))] = find_root(parent, corner_of(g / 3, v));
    }
  }
  std::vector<int> first(mesh.vertices.size(), -1);
  std::vector<char> bad(mesh.vertices.size(), 0);
  for (int c = 0; c < 3 * nf; ++c) {
    const int v = mesh.faces[c / 3][c % 3];
    const int r = find_root(parent, c);
    if (first[v] < 0) {
      first[v] = r;
    } else if (first[v] != r && !bad[v]) {
      bad[v] = 1;
      if (t.nonmanifold_vertices++ == 0) t.nonmanifold_vertex_example = v;
    }
  }
  return t;
}

/// Per-corner texture indices (TextureCoords::face) kept parallel to the faces, or null.
using CornerUv = std::vector<std::array<int, 3>>;

void flip_face(SurfaceMesh& mesh, CornerUv* uv, std::size_t f) {
  std::swap(mesh.faces[f][1], mesh.faces[f][2]);
  if (uv) std::swap((*uv)[f][1], (*uv)[f][2]);
}

/// Drops faces with a repeated vertex and repeated copies of a face (same corners in the same cyclic order).
void clean_faces(std::vector<Face>& faces, CornerUv* uv, int& repeated_vertex, int& duplicates) {
  repeated_vertex = duplicates = 0;
  std::vector<std::pair<Face, int>> keyed;
  keyed.reserve(faces.size());
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const Face& f = faces[i];
    if (f[0] == f[1] || f[1] == f[2] || f[2] == f[0]) {
      ++repeated_vertex;
      continue;
    }
    const int r = int(std::min_element(f.begin(), f.end()) - f.begin());
    keyed.push_back({Face{f[r], f[(r + 1) % 3], f[(r + 2) % 3]}, int(i)});
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<char> keep(faces.size(), 0);
  for (std::size_t i = 0; i < keyed.size(); ++i) {
    if (i > 0 && keyed[i].first == keyed[i - 1].first) {
      ++duplicates;
    } else {
      keep[keyed[i].second] = 1;
    }
  }
  std::size_t out = 0;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    if (!keep[i]) continue;
    if (uv) (*uv)[out] = (*uv)[i];
    faces[out++] = faces[i];
  }
  faces.resize(out);
  if (uv) uv->resize(out);
}

/// Removes vertices no face uses; returns how many.
int remove_unused_vertices(SurfaceMesh& mesh) {
  std::vector<int> remap(mesh.vertices.size(), -1);
  for (const Face& f : mesh.faces) {
    for (int v : f) remap[v] = 0;
  }
  int next = 0;
  for (std::size_t v = 0; v < remap.size(); ++v) {
    if (remap[v] == 0) {
      mesh.vertices[next] = mesh.vertices[v];
      remap[v] = next++;
    }
  }
  const int removed = int(mesh.vertices.size()) - next;
  mesh.vertices.resize(next);
  for (Face& f : mesh.faces) {
    for (int& v : f) v = remap[v];
  }
  return removed;
}

/// Merges vertices at exactly the same position when the merged mesh stays manifold (a seam split for
/// texture or normals); two solids touching at a point keep their separate vertices.
void merge_duplicate_positions(SurfaceMesh& mesh, CornerUv* uv, ValidationReport& report) {
  std::vector<int> order(mesh.vertices.size());
  std::iota(order.begin(), order.end(), 0);
  auto less = [&](int a, int b) {
    const Vec3 &p = mesh.vertices[a], &q = mesh.vertices[b];
    return std::lexicographical_compare(p.data(), p.data() + 3, q.data(), q.data() + 3) || (p == q && a < b);
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<int> remap(mesh.vertices.size());
  std::iota(remap.begin(), remap.end(), 0);
  int merged = 0;
  for (std::size_t i = 1; i < order.size(); ++i) {
    if (mesh.vertices[order[i]] == mesh.vertices[order[i - 1]]) {
      remap[order[i]] = remap[order[i - 1]];
      ++merged;
    }
  }
  if (merged == 0) return;
  SurfaceMesh candidate = mesh;
  for (Face& f : candidate.faces) {
    for (int& v : f) v = remap[v];
  }
  CornerUv candidate_uv = uv ? *uv : CornerUv{};
  int repeated = 0, duplicates = 0;
  clean_faces(candidate.faces, uv ? &candidate_uv : nullptr, repeated, duplicates);
  const Topology t = analyze(candidate);
  if (!t.manifold() || candidate.faces.empty()) {
    report.warnings.push_back(
        std::to_string(merged) +
        " vertices share their position with another vertex; left unmerged because merging "
        "would make " +
        std::to_string(t.nonmanifold_edges) + " edges and " + std::to_string(t.nonmanifold_vertices) +
        " vertices non-manifold");
    return;
  }
  remove_unused_vertices(candidate);
  mesh = std::move(candidate);
  if (uv) *uv = std::move(candidate_uv);
  report.duplicate_vertices_merged = merged;
  report.degenerate_faces_removed += repeated;
  report.duplicate_faces_removed += duplicates;
  std::string what =
      "merged " + std::to_string(merged) + " vertices that shared their position with another vertex";
  if (repeated + duplicates > 0) {
    what += " (dropping " + std::to_string(repeated + duplicates) +
            " faces that became degenerate or duplicated)";
  }
  report.repairs.push_back(what);
}

/// Makes the orientation of each component consistent by BFS over faces (flipping the minority);
/// returns the component of each face and the number of components.
int orient_consistently(SurfaceMesh& mesh, CornerUv* uv, const Topology& t, std::vector<int>& component,
                        ValidationReport& report) {
  const int nf = int(mesh.faces.size());
  component.assign(nf, -1);
  std::vector<char> flip(nf, 0);
  int count = 0;
  long flipped_total = 0;
  std::vector<int> members, queue;
  for (int seed = 0; seed < nf; ++seed) {
    if (component[seed] >= 0) continue;
    members.clear();
    queue.assign(1, seed);
    component[seed] = count;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const int f = queue[q];
      members.push_back(f);
      for (int k = 0; k < 3; ++k) {
        const int h = t.opposite[3 * f + k];
        const int g = h / 3;
        // Consistent neighbours traverse the shared edge in opposite directions.
        const bool consistent = mesh.faces[g][h % 3] == mesh.faces[f][(k + 1) % 3];
        const char need = char(consistent ? flip[f] : !flip[f]);
        if (component[g] < 0) {
          component[g] = count;
          flip[g] = need;
          queue.push_back(g);
        } else if (flip[g] != need) {
          const Face& a = mesh.faces[f];
          reject("not orientable (like a Moebius strip): faces " + std::to_string(f) + " and " +
                 std::to_string(g) + " cannot agree on an orientation across the edge between vertices " +
                 std::to_string(a[k]) + " and " + std::to_string(a[(k + 1) % 3]) + " at " +
                 point_str(mesh.vertices[a[k]]));
        }
      }
    }
    long flipped = 0;
    for (int f : members) flipped += flip[f];
    const bool invert = 2 * flipped > long(members.size());
    for (int f : members) {
      if (flip[f] != char(invert)) flip_face(mesh, uv, f);
    }
    flipped_total += invert ? long(members.size()) - flipped : flipped;
    ++count;
  }
  if (flipped_total > 0) {
    report.faces_reoriented += int(flipped_total);
    report.repairs.push_back("reoriented " + std::to_string(flipped_total) +
                             " faces to agree with their neighbours");
  }
  return count;
}

/// Orients every component outward: a shell inside an odd number of other shells bounds a cavity and
/// faces inward, every other shell faces outward (so the total signed volume is the solid's volume).
void orient_outward(SurfaceMesh& mesh, CornerUv* uv, const std::vector<int>& component, int components,
                    ValidationReport& report) {
  std::vector<std::vector<Face>> shells(components);
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) shells[component[f]].push_back(mesh.faces[f]);
  std::vector<bool> reverse(components, false);
  for (int c = 0; c < components; ++c) {
    const Vec3 o = mesh.vertices[shells[c].front()[0]];
    double six_v = 0;
    for (const Face& f : shells[c]) {
      six_v += (mesh.vertices[f[0]] - o).dot((mesh.vertices[f[1]] - o).cross(mesh.vertices[f[2]] - o));
    }
    int depth = 0;
    for (int d = 0; d < components && components > 1; ++d) {
      if (d != c && std::abs(detail::winding_number(mesh.vertices, shells[d], o)) > 0.5) ++depth;
    }
    reverse[c] = (six_v < 0) != (depth % 2 == 1);
  }
  long flipped = 0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    if (reverse[component[f]]) {
      flip_face(mesh, uv, f);
      ++flipped;
    }
  }
  if (flipped == 0) return;
  report.faces_reoriented += int(flipped);
  report.repairs.push_back(components == 1
                               ? "reversed all " + std::to_string(flipped) +
                                     " faces: the surface faced inward (negative enclosed volume)"
                               : "reoriented " + std::to_string(flipped) +
                                     " faces so that outer shells face outward and cavities inward");
}

// Edges whose two faces turn back on each other (ValidationReport::folded_edges), with a warning naming the
// first. hand.off has two, a turned-over sliver pair near one finger: same-triangulation and FEM leaves met
// the input there (docs/mapping.md).
int count_folded_edges(const SurfaceMesh& mesh, std::vector<std::string>& warnings) {
  std::vector<Vec3> normal(mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) normal[f] = face_normal(mesh, mesh.faces[f]).normalized();
  std::map<std::pair<int, int>, int> first_face;
  int folded = 0;
  Vec3 example = Vec3::Zero();
  for (int f = 0; f < int(mesh.faces.size()); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.faces[f][k], b = mesh.faces[f][(k + 1) % 3];
      const auto [it, inserted] = first_face.emplace(std::minmax(a, b), f);
      if (inserted || !(normal[it->second].dot(normal[f]) < -0.9)) continue;
      if (folded++ == 0) example = 0.5 * (mesh.vertices[a] + mesh.vertices[b]);
    }
  }
  if (folded > 0) {
    warnings.push_back(std::to_string(folded) + " folded edges (the two faces turn back on each other, normals " +
                       "at more than 154 degrees, e.g. near " + point_str(example) +
                       "): the first leaves may cross the input there");
  }
  return folded;
}

/// Removes near-zero-area faces of a closed, manifold, consistently oriented mesh where that is safe:
/// a needle (one very short edge) by collapsing that edge when the link condition holds and no neighbouring
/// face flips; a cap (a corner on the opposite edge) by flipping its longest edge when the new edge is not
/// already present and both new faces keep the neighbour's orientation. Returns the faces still degenerate.
int remove_degenerate_faces(SurfaceMesh& mesh, CornerUv* uv, double min_twice_area) {
  const int nf = int(mesh.faces.size());
  std::vector<std::vector<int>> incident(mesh.vertices.size());
  for (int f = 0; f < nf; ++f) {
    for (int v : mesh.faces[f]) incident[v].push_back(f);
  }
  std::vector<char> alive(nf, 1);
  int alive_faces = nf;
  auto has = [&](int f, int v) {
    const Face& F = mesh.faces[f];
    return F[0] == v || F[1] == v || F[2] == v;
  };
  // Faces around v (incident lists are updated lazily: filter out dead faces and faces v left).
  auto faces_of = [&](int v) -> const std::vector<int>& {
    auto& list = incident[v];
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    list.erase(std::remove_if(list.begin(), list.end(), [&](int f) { return !alive[f] || !has(f, v); }),
               list.end());
    return list;
  };
  auto ring = [&](int v) {
    std::vector<int> r;
    for (int f : faces_of(v)) {
      for (int w : mesh.faces[f]) {
        if (w != v) r.push_back(w);
      }
    }
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
    return r;
  };
  auto other_face = [&](int a, int b, int exclude) {
    for (int g : faces_of(a)) {
      if (g != exclude && has(g, b)) return g;
    }
    return -1;
  };
  auto third = [&](int f, int a, int b) {
    for (int w : mesh.faces[f]) {
      if (w != a && w != b) return w;
    }
    return -1;
  };
  auto normal = [&](const Face& f) {
    return Vec3((mesh.vertices[f[1]] - mesh.vertices[f[0]]).cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]));
  };

  auto try_collapse = [&](int f, int k) {
    const int u = mesh.faces[f][k], v = mesh.faces[f][(k + 1) % 3];
    const int g = other_face(u, v, f);
    if (g < 0 || alive_faces <= 4) return false;
    const int c = third(f, u, v), d = third(g, u, v);
    if (c == d) return false;
    // Link condition: u and v share exactly the two opposite corners, so the collapse keeps the mesh
    // manifold.
    const std::vector<int> ru = ring(u), rv = ring(v);
    std::vector<int> common;
    std::set_intersection(ru.begin(), ru.end(), rv.begin(), rv.end(), std::back_inserter(common));
    if (common.size() != 2) return false;
    const std::vector<int> moved = faces_of(v);
    for (int h : moved) {
      if (h == f || h == g) continue;
      Face after = mesh.faces[h];
      for (int& w : after) w = w == v ? u : w;
      const Vec3 n0 = normal(mesh.faces[h]), n1 = normal(after);
      if (n0.norm() > min_twice_area && n0.dot(n1) <= 0) return false;
    }
    alive[f] = alive[g] = 0;
    alive_faces -= 2;
    for (int h : moved) {
      if (!alive[h]) continue;
      for (int& w : mesh.faces[h]) w = w == v ? u : w;
      incident[u].push_back(h);
    }
    incident[v].clear();
    return true;
  };

  auto try_flip = [&](int f, int k) {
    const int a = mesh.faces[f][k], b = mesh.faces[f][(k + 1) % 3], c = mesh.faces[f][(k + 2) % 3];
    const int g = other_face(a, b, f);
    if (g < 0) return false;
    const int d = third(g, a, b);
    if (d == c) return false;
    const std::vector<int> rc = ring(c);
    if (std::binary_search(rc.begin(), rc.end(), d)) return false;
    const Face f_new{c, a, d}, g_new{c, d, b};
    const Vec3 n = normal(mesh.faces[g]);
    const Vec3 nf_new = normal(f_new), ng_new = normal(g_new);
    if (nf_new.dot(n) <= 0 || ng_new.dot(n) <= 0) return false;
    if (nf_new.norm() < min_twice_area || ng_new.norm() < min_twice_area) return false;
    if (uv) {
      // Each new corner takes the texture index its vertex had in the old face it comes from.
      auto corner = [&](int face, int v) {
        for (int k = 0; k < 3; ++k) {
          if (mesh.faces[face][k] == v) return (*uv)[face][k];
        }
        return -1;
      };
      const std::array<int, 3> f_uv{corner(f, c), corner(f, a), corner(g, d)};
      const std::array<int, 3> g_uv{corner(f, c), corner(g, d), corner(g, b)};
      (*uv)[f] = f_uv;
      (*uv)[g] = g_uv;
    }
    mesh.faces[f] = f_new;
    mesh.faces[g] = g_new;
    incident[d].push_back(f);
    incident[c].push_back(g);
    return true;
  };

  for (int pass = 0; pass < 4; ++pass) {
    bool changed = false;
    for (int f = 0; f < nf; ++f) {
      if (!alive[f] || twice_area(mesh, mesh.faces[f]) >= min_twice_area) continue;
      double len[3];
      for (int k = 0; k < 3; ++k)
        len[k] = (mesh.vertices[mesh.faces[f][(k + 1) % 3]] - mesh.vertices[mesh.faces[f][k]]).norm();
      const int kmin = int(std::min_element(len, len + 3) - len),
                kmax = int(std::max_element(len, len + 3) - len);
      // A needle's shortest edge is far shorter than the others; a cap's edges are all comparable.
      const bool needle = len[kmin] < 0.1 * len[kmax];
      if (needle ? try_collapse(f, kmin) || try_flip(f, kmax) : try_flip(f, kmax) || try_collapse(f, kmin)) {
        changed = true;
      }
    }
    if (!changed) break;
  }
  std::size_t out = 0;
  int remaining = 0;
  for (int f = 0; f < nf; ++f) {
    if (!alive[f]) continue;
    remaining += twice_area(mesh, mesh.faces[f]) < min_twice_area;
    if (uv) (*uv)[out] = (*uv)[f];
    mesh.faces[out++] = mesh.faces[f];
  }
  mesh.faces.resize(out);
  if (uv) uv->resize(out);
  return remaining;
}

}  // namespace

ValidationReport validate(SurfaceMesh& mesh, const ValidationOptions& options, TextureCoords* texture) {
  ValidationReport report;
  CornerUv* uv = texture && !texture->face.empty() ? &texture->face : nullptr;
  if (uv && uv->size() != mesh.faces.size()) {
    throw UsageError("texture coordinates have " + std::to_string(uv->size()) + " faces but the mesh has " +
                     std::to_string(mesh.faces.size()));
  }
  if (mesh.faces.empty()) reject("the mesh is empty (no faces)");
  {
    ScopedTimer timer(report.stats, "validate.topology");
    const long nv = long(mesh.vertices.size());
    for (std::size_t i = 0; i < mesh.faces.size(); ++i) {
      for (int v : mesh.faces[i]) {
        if (v < 0 || v >= nv) {
          reject("face " + std::to_string(i) + " uses vertex " + std::to_string(v) + ", out of range 0.." +
                 std::to_string(nv - 1));
        }
      }
    }
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      if (!mesh.vertices[i].allFinite())
        reject("vertex " + std::to_string(i) + " has a non-finite coordinate");
    }
    int repeated = 0, duplicates = 0;
    clean_faces(mesh.faces, uv, repeated, duplicates);
    if (repeated > 0) {
      report.degenerate_faces_removed += repeated;
      report.repairs.push_back("dropped " + std::to_string(repeated) + " faces that use one vertex twice");
    }
    if (duplicates > 0) {
      report.duplicate_faces_removed += duplicates;
      report.repairs.push_back("dropped " + std::to_string(duplicates) + " repeated copies of faces");
    }
    if (mesh.faces.empty()) reject("no face with three distinct vertices");
    report.unused_vertices_removed = remove_unused_vertices(mesh);
    if (report.unused_vertices_removed > 0) {
      report.repairs.push_back("removed " + std::to_string(report.unused_vertices_removed) +
                               " vertices no face uses");
    }

    // Normalization divides by the size and subtracts the injection point: both must keep enough bits.
    const BoundingBox box = bounding_box(mesh);
    const double diagonal = box.diagonal();
    const double offset = (0.5 * (box.min + box.max)).norm();
    if (!(diagonal >= 1e-150) || diagonal > 1e150) {
      reject("bounding-box diagonal " + num_str(diagonal) +
             " is outside [1e-150, 1e150]: normalization would lose precision; rescale the input");
    }
    if (offset > 1e12 * diagonal) {
      reject("the mesh is " + num_str(diagonal) + " across but centred " + num_str(offset) +
             " from the origin (ratio above 1e12): its coordinates keep too few significant digits; "
             "translate it");
    }

    merge_duplicate_positions(mesh, uv, report);
    const Topology t = analyze(mesh);
    if (t.boundary_edges > 0) {
      reject("not closed: " + std::to_string(t.boundary_edges) + " boundary edges (e.g. between vertices " +
             std::to_string(t.boundary_example[0]) + " and " + std::to_string(t.boundary_example[1]) +
             " at " + point_str(mesh.vertices[t.boundary_example[0]]) + ")");
    }
    if (t.nonmanifold_edges > 0) {
      reject(std::to_string(t.nonmanifold_edges) +
             " non-manifold edges shared by more than two faces (e.g. " +
             std::to_string(t.nonmanifold_example_faces) + " faces on the edge between vertices " +
             std::to_string(t.nonmanifold_example[0]) + " and " + std::to_string(t.nonmanifold_example[1]) +
             " at " + point_str(mesh.vertices[t.nonmanifold_example[0]]) + ")");
    }
    if (t.nonmanifold_vertices > 0) {
      reject(std::to_string(t.nonmanifold_vertices) +
             " non-manifold vertices where separate fans of faces meet (e.g. vertex " +
             std::to_string(t.nonmanifold_vertex_example) + " at " +
             point_str(mesh.vertices[t.nonmanifold_vertex_example]) + ")");
    }
    std::vector<int> component;
    report.components = orient_consistently(mesh, uv, t, component, report);
    if (report.components > 1 && !options.allow_multiple_components) {
      std::vector<int> size(report.components, 0);
      for (int c : component) ++size[c];
      reject(std::to_string(report.components) + " connected components (face counts " +
             std::to_string(size[0]) + ", " + std::to_string(size[1]) +
             (report.components > 2 ? ", ..." : "") + "); the foliation needs one solid");
    }
    orient_outward(mesh, uv, component, report.components, report);

    const double min_area = options.degenerate_area_ratio * diagonal * diagonal;
    int degenerate = 0;
    for (const Face& f : mesh.faces) degenerate += 0.5 * twice_area(mesh, f) < min_area;
    if (degenerate > 0) {
      report.degenerate_faces_remaining = remove_degenerate_faces(mesh, uv, 2 * min_area);
      remove_unused_vertices(mesh);
      const int removed = degenerate - report.degenerate_faces_remaining;
      report.degenerate_faces_removed += removed;
      if (removed > 0) {
        report.repairs.push_back("removed " + std::to_string(removed) +
                                 " near-zero-area faces by edge collapses and flips (area below " +
                                 num_str(options.degenerate_area_ratio) + " x diagonal^2)");
      }
      if (report.degenerate_faces_remaining > 0) {
        report.warnings.push_back(std::to_string(report.degenerate_faces_remaining) +
                                  " near-zero-area faces could not be removed safely (area below " +
                                  num_str(options.degenerate_area_ratio) + " x diagonal^2)");
      }
    }

    if (options.flatten_folds) {
      // Every inward offset of a fold vertex leaves the solid, so without the repair the first leaves cross
      // the input there (hand.off from its second point: 3 crossing pairs at its vertices 1143, 1151 and 1185;
      // docs/fem.md).
      const std::vector<Vec3> given = mesh.vertices;
      const double given_volume = enclosed_volume(mesh);
      report.fold_vertices_remaining = flatten_folds(mesh);
      double largest = 0;
      for (std::size_t v = 0; v < given.size(); ++v) {
        if (mesh.vertices[v] == given[v]) continue;
        ++report.fold_vertices_moved;
        largest = std::max(largest, (mesh.vertices[v] - given[v]).norm());
      }
      std::string refused;
      const double change = std::abs(enclosed_volume(mesh) - given_volume) / std::abs(given_volume);
      if (report.fold_vertices_moved > 0) {
        // A flap is thin: flattening it barely changes the solid (dino.off 7e-5 of its volume, hand.off 6e-5).
        // A larger change means the vertices were a sharp feature, e.g. a knife edge, that the repair would
        // flatten away; a self-intersection means a flap was pushed through another part of the surface.
        // Either way the input stays as given.
        if (!(change <= options.flatten_folds_volume_change)) {
          refused = "flattening them would change the volume by " + num_str(change) + " (more than " +
                    num_str(options.flatten_folds_volume_change) + ")";
        } else if (options.check_self_intersections && detail::find_self_intersections(mesh).pairs > 0) {
          refused = "flattening them made faces intersect";
        }
      }
      if (!refused.empty()) {
        mesh.vertices = given;
        std::vector<char> fold;
        offset_directions(mesh, fold);
        report.fold_vertices_moved = 0;
        report.fold_vertices_remaining = int(std::count(fold.begin(), fold.end(), 1));
      } else if (report.fold_vertices_moved > 0) {
        report.repairs.push_back("moved " + std::to_string(report.fold_vertices_moved) +
                                 " vertices to flatten flaps folded into the solid (largest move " +
                                 num_str(largest / diagonal) + " of the diagonal, volume change " +
                                 num_str(change) + ")");
      }
      if (report.fold_vertices_remaining > 0) {
        report.warnings.push_back(
            std::to_string(report.fold_vertices_remaining) +
            " vertices with no inward offset direction (a folded flap or a sharp edge) are left in place: " +
            (refused.empty() ? "flattening them would move them further than their longest edge" : refused) +
            "; the first leaves may cross the input there");
      }
    }
    report.folded_edges = count_folded_edges(mesh, report.warnings);

    report.volume = enclosed_volume(mesh);
    if (!(report.volume > options.degenerate_area_ratio * diagonal * diagonal * diagonal)) {
      reject("the surface encloses no volume (" + num_str(report.volume) +
             " for a bounding-box diagonal of " + num_str(diagonal) + ")");
    }
  }

  if (options.check_self_intersections) {
    ScopedTimer timer(report.stats, "validate.self_intersections");
    const detail::SelfIntersections s = detail::find_self_intersections(mesh);
    report.self_intersections_checked = true;
    if (s.pairs > 0) {
      const Face& a = mesh.faces[s.example_first];
      reject("self-intersecting: " + std::to_string(s.pairs) + " pairs of faces intersect (e.g. faces " +
             std::to_string(s.example_first) + " and " + std::to_string(s.example_second) + " near " +
             point_str((mesh.vertices[a[0]] + mesh.vertices[a[1]] + mesh.vertices[a[2]]) / 3.0) + ")");
    }
  }

  report.vertices = int(mesh.vertices.size());
  report.faces = int(mesh.faces.size());
  report.genus = genus(mesh);
  report.area = surface_area(mesh);
  report.bbox = bounding_box(mesh);
  report.stats.add_count("validate.faces", report.faces);
  return report;
}

}  // namespace foliate
