// Validation's repairs: each changes the mesh only where that is safe and records what it did.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>

#include "foliate/input/detail/validation.hpp"
#include "foliate/mesh/detail/self_intersections.hpp"
#include "foliate/mesh/detail/winding_number.hpp"

namespace foliate::detail {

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
      if (d != c && std::abs(winding_number(mesh.vertices, shells[d], o)) > 0.5) ++depth;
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

void flatten_input_folds(SurfaceMesh& mesh, const ValidationOptions& options, double diagonal,
                         ValidationReport& report) {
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
      } else if (options.check_self_intersections && find_self_intersections(mesh).pairs > 0) {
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

}  // namespace foliate::detail
