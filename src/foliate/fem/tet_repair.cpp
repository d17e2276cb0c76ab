#include "foliate/fem/detail/tet_repair.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace foliate::detail {
namespace {

double volume(const std::vector<Vec3>& p, const std::array<int, 4>& t) {
  return (p[t[1]] - p[t[0]]).dot((p[t[2]] - p[t[0]]).cross(p[t[3]] - p[t[0]])) / 6.0;
}

/// Gradient of a tet's signed volume with respect to its vertex `i`: a third of the opposite face's area
/// vector, pointing to the side where the volume is positive.
Vec3 volume_gradient(const std::vector<Vec3>& p, const std::array<int, 4>& t, int i) {
  const Vec3 &p0 = p[t[0]], &p1 = p[t[1]], &p2 = p[t[2]], &p3 = p[t[3]];
  const Vec3 g1 = (p2 - p0).cross(p3 - p0) / 6.0;
  const Vec3 g2 = (p3 - p0).cross(p1 - p0) / 6.0;
  const Vec3 g3 = (p1 - p0).cross(p2 - p0) / 6.0;
  switch (i) {
    case 1: return g1;
    case 2: return g2;
    case 3: return g3;
    default: return -(g1 + g2 + g3);
  }
}

class Repair {
 public:
  Repair(TetMesh& mesh, std::vector<char>& fixed, const TetRepairOptions& options)
      : mesh_(mesh), fixed_(fixed), options_(options), alive_(mesh.tets.size(), 1) {
    // Vertex-to-tet incidences (CSR).
    start_.assign(mesh.vertices.size() + 1, 0);
    for (const auto& t : mesh.tets)
      for (int v : t) ++start_[v + 1];
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v) start_[v + 1] += start_[v];
    star_.resize(start_.back());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (int t = 0; t < int(mesh.tets.size()); ++t)
      for (int v : mesh.tets[t]) star_[fill[v]++] = t;
  }

  TetRepairResult run(std::vector<int> inverted) {
    TetRepairResult r;
    r.inverted = int(inverted.size());
    for (int t : inverted) {
      bool all_fixed = true;
      for (int v : mesh_.tets[t]) all_fixed = all_fixed && fixed_[v];
      r.inverted_boundary += all_fixed ? 1 : 0;
    }
    std::vector<int> free;
    for (int round = 0; round < options_.rounds && !inverted.empty(); ++round) {
      // Boundary tets first: removing one can leave its neighbours as the new boundary tets to remove.
      for (bool removed = true; removed;) {
        removed = false;
        for (int t : inverted) {
          if (alive_[t] && peelable(t)) {
            alive_[t] = 0;
            ++r.peeled;
            removed = true;
          }
        }
        inverted = still_inverted(inverted);
      }
      if (inverted.empty()) break;
      // The interior vertices of the inverted tets, and from the second round on one more ring around them.
      std::vector<char> mark(mesh_.vertices.size(), 0);
      std::vector<int> next;
      for (int v : free) mark[v] = 1;
      next = free;
      for (int t : inverted) {
        for (int v : mesh_.tets[t]) {
          if (!fixed_[v] && !mark[v]) {
            mark[v] = 1;
            next.push_back(v);
          }
        }
      }
      if (round > 0) {
        const std::size_t n = next.size();
        for (std::size_t k = 0; k < n; ++k) {
          for (int s = start_[next[k]]; s < start_[next[k] + 1]; ++s) {
            if (!alive_[star_[s]]) continue;
            for (int v : mesh_.tets[star_[s]]) {
              if (!fixed_[v] && !mark[v]) {
                mark[v] = 1;
                next.push_back(v);
              }
            }
          }
        }
      }
      free = next;
      for (int v : free) {
        if (!relocate(v)) continue;
        ++r.relocated;
        for (int s = start_[v]; s < start_[v + 1]; ++s) touched_.push_back(star_[s]);
      }
      // Relocation may invert other tets of a star while raising its minimum: recheck every star touched.
      std::vector<int> check = inverted;
      for (int v : free)
        for (int s = start_[v]; s < start_[v + 1]; ++s) check.push_back(star_[s]);
      std::sort(check.begin(), check.end());
      check.erase(std::unique(check.begin(), check.end()), check.end());
      inverted = still_inverted(check);
    }
    r.repaired = inverted.empty() && well_shaped();
    if (r.peeled > 0) compact();
    r.connectivity_changed = r.peeled > 0;
    return r;
  }

 private:
  /// The relocated stars must not hold near-flat tets with an interior vertex: their stiffness entries would
  /// dominate L_II. Tets with four boundary vertices do not enter it.
  bool well_shaped() const {
    for (int t : touched_) {
      if (!alive_[t]) continue;
      const auto& q = mesh_.tets[t];
      bool all_fixed = true;
      double l2 = 0;
      for (int a = 0; a < 4; ++a) {
        all_fixed = all_fixed && fixed_[q[a]];
        for (int b = a + 1; b < 4; ++b) l2 += (mesh_.vertices[q[a]] - mesh_.vertices[q[b]]).squaredNorm();
      }
      if (all_fixed) continue;
      const double l = std::sqrt(l2 / 6.0);
      if (!(6.0 * std::sqrt(2.0) * volume(mesh_.vertices, q) >= options_.min_quality * l * l * l)) return false;
    }
    return true;
  }

  std::vector<int> still_inverted(const std::vector<int>& tets) const {
    std::vector<int> out;
    for (int t : tets) {
      if (alive_[t] && !(volume(mesh_.vertices, mesh_.tets[t]) > 0)) out.push_back(t);
    }
    return out;
  }

  /// Alive tets containing all of `verts` (looked up in the star of the first).
  int count_containing(const std::array<int, 3>& verts, int excluded) const {
    int n = 0;
    for (int s = start_[verts[0]]; s < start_[verts[0] + 1]; ++s) {
      const int t = star_[s];
      if (!alive_[t] || t == excluded) continue;
      const auto& q = mesh_.tets[t];
      if (std::find(q.begin(), q.end(), verts[1]) != q.end() && std::find(q.begin(), q.end(), verts[2]) != q.end()) ++n;
    }
    return n;
  }

  /// Whether some boundary face other than those of tet `excluded` contains the edge (a, b).
  bool boundary_edge(int a, int b, int excluded) const {
    for (int s = start_[a]; s < start_[a + 1]; ++s) {
      const int t = star_[s];
      if (!alive_[t] || t == excluded) continue;
      const auto& q = mesh_.tets[t];
      if (std::find(q.begin(), q.end(), b) == q.end()) continue;
      for (int c : q) {
        if (c != a && c != b && count_containing({a, b, c}, -1) == 1) return true;
      }
    }
    return false;
  }

  /// An inverted tet with four boundary vertices and at least two boundary faces lies folded over the boundary:
  /// removing it unfolds the boundary there (with two faces, its other two replace them: an edge flip), and
  /// every boundary vertex stays one. With fewer boundary faces its neighbours would stay folded over each
  /// other. A flip is refused when the new edge is already a boundary edge (the boundary stays a 2-manifold).
  bool peelable(int t) const {
    const auto& q = mesh_.tets[t];
    for (int v : q)
      if (!fixed_[v]) return false;
    std::array<bool, 4> on{};  // whether the face opposite vertex k is on the boundary
    int n = 0;
    for (int k = 0; k < 4; ++k) {
      on[k] = count_containing({q[(k + 1) % 4], q[(k + 2) % 4], q[(k + 3) % 4]}, t) == 0;
      n += on[k] ? 1 : 0;
    }
    if (n < 2) return false;
    if (n == 2) {
      // The boundary faces are those opposite vertices i and j; the new boundary edge joins i and j.
      int i = -1, j = -1;
      for (int k = 0; k < 4; ++k) {
        if (on[k]) (i < 0 ? i : j) = k;
      }
      if (boundary_edge(q[i], q[j], t)) return false;
    }
    return true;
  }

  /// Cyclic projections of vertex v onto the half-spaces {height above the opposite face >= margin sqrt(area)}
  /// of its alive tets; the result is kept when the star's smallest relative height rose.
  bool relocate(int v) {
    struct Plane {
      Vec3 normal;   // unit, towards positive volume
      double offset; // height(x) = normal . x - offset
      double need;   // margin times sqrt of the opposite face's area
    };
    std::vector<Plane> planes;
    for (int s = start_[v]; s < start_[v + 1]; ++s) {
      const int t = star_[s];
      if (!alive_[t]) continue;
      const auto& q = mesh_.tets[t];
      const int i = int(std::find(q.begin(), q.end(), v) - q.begin());
      const Vec3 g = volume_gradient(mesh_.vertices, q, i);
      const double len = g.norm();  // a third of the opposite face's area
      if (!(len > 0)) return false;
      Plane p;
      p.normal = g / len;
      p.offset = p.normal.dot(mesh_.vertices[v]) - volume(mesh_.vertices, q) / len;
      p.need = options_.margin * std::sqrt(3.0 * len);
      planes.push_back(p);
    }
    auto score = [&](const Vec3& x) {
      double m = std::numeric_limits<double>::infinity();
      for (const Plane& p : planes) m = std::min(m, (p.normal.dot(x) - p.offset) / p.need);
      return m;
    };
    const Vec3 x0 = mesh_.vertices[v];
    Vec3 x = x0;
    for (int it = 0; it < 100; ++it) {
      const Plane* worst = nullptr;
      double deficit = 0;
      for (const Plane& p : planes) {
        const double d = p.need - (p.normal.dot(x) - p.offset);
        if (d > deficit) {
          deficit = d;
          worst = &p;
        }
      }
      if (!worst) break;
      x += deficit * worst->normal;
    }
    if (!(score(x) > score(x0))) return false;
    // Raising the star's minimum could still turn a positive tet negative: that would spread the damage.
    for (const Plane& p : planes) {
      if (p.normal.dot(x0) - p.offset > 0 && !(p.normal.dot(x) - p.offset > 0)) return false;
    }
    mesh_.vertices[v] = x;
    return true;
  }

  /// Drops the removed tets and the vertices left in no tet.
  void compact() {
    std::vector<int> index(mesh_.vertices.size(), -1);
    std::vector<std::array<int, 4>> tets;
    for (std::size_t t = 0; t < mesh_.tets.size(); ++t) {
      if (!alive_[t]) continue;
      tets.push_back(mesh_.tets[t]);
      for (int v : mesh_.tets[t]) index[v] = 0;
    }
    std::vector<Vec3> vertices;
    std::vector<char> fixed;
    for (std::size_t v = 0; v < index.size(); ++v) {
      if (index[v] < 0) continue;
      index[v] = int(vertices.size());
      vertices.push_back(mesh_.vertices[v]);
      fixed.push_back(fixed_[v]);
    }
    for (auto& t : tets)
      for (int& v : t) v = index[v];
    mesh_.vertices = std::move(vertices);
    mesh_.tets = std::move(tets);
    fixed_ = std::move(fixed);
  }

  TetMesh& mesh_;
  std::vector<char>& fixed_;
  const TetRepairOptions& options_;
  std::vector<char> alive_;
  std::vector<int> start_, star_;
  std::vector<int> touched_;  ///< tets of the relocated vertices' stars
};

}  // namespace

TetRepairResult repair_inverted_tets(TetMesh& mesh, std::vector<char>& fixed, const TetRepairOptions& options) {
  std::vector<int> inverted;
  for (int t = 0; t < int(mesh.tets.size()); ++t) {
    if (!(volume(mesh.vertices, mesh.tets[t]) > 0)) inverted.push_back(t);
  }
  if (inverted.empty()) {
    TetRepairResult r;
    r.repaired = true;
    return r;
  }
  return Repair(mesh, fixed, options).run(std::move(inverted));
}

}  // namespace foliate::detail
