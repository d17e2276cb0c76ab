#include "foliate/mapping/same_triangulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "foliate/core/errors.hpp"
#include "foliate/leaves/pull_back.hpp"
#include "foliate/mapping/detail/triangle_bvh.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/metrics/distance.hpp"
#include "foliate/metrics/nesting.hpp"

namespace foliate {
namespace {

using detail::TriangleBvh;

struct FaceCheck {
  std::vector<char> bad;  ///< flipped or degenerate
  int flipped = 0;
  int degenerate = 0;
};

// A projected triangle is flipped when its normal opposes the normal of the leaf face closest to its centroid,
// degenerate when its area is below `min_area`.
FaceCheck check_faces(const SurfaceMesh& m, const TriangleBvh& leaf, double min_area) {
  FaceCheck c;
  c.bad.assign(m.faces.size(), 0);
  for (size_t f = 0; f < m.faces.size(); ++f) {
    const Vec3 &a = m.vertices[m.faces[f][0]], &b = m.vertices[m.faces[f][1]], &d = m.vertices[m.faces[f][2]];
    const Vec3 n = face_normal(m, m.faces[f]);
    if (0.5 * n.norm() < min_area) {
      ++c.degenerate;
      c.bad[f] = 1;
      continue;
    }
    const TriangleBvh::Closest q = leaf.closest((a + b + d) / 3.0);
    if (n.dot(leaf.face_normal(q.face)) < 0) {
      ++c.flipped;
      c.bad[f] = 1;
    }
  }
  return c;
}

// Distinct crossings of the ray source + t dir (t > 0) with the leaf: hits on a shared edge count once.
std::vector<double> crossings(const TriangleBvh& leaf, const Vec3& source, const Vec3& dir) {
  std::vector<double> t;
  for (const TriangleBvh::Hit& h : leaf.all_hits(source, dir)) t.push_back(h.t);
  std::sort(t.begin(), t.end());
  std::vector<double> distinct;
  for (double x : t) {
    if (distinct.empty() || x - distinct.back() > 1e-9 * std::max(1.0, x)) distinct.push_back(x);
  }
  return distinct;
}

Vec3 project_vertex(const Vec3& v, const Vec3& normal, const TriangleBvh& leaf, const Vec3& source,
                    const SameTriangulationOptions& o, double eps, bool* fallback) {
  const TriangleBvh::Closest closest = leaf.closest(v);
  *fallback = false;
  if (o.projection == Projection::closest_point) return closest.point;
  const Vec3 radial = v - source;
  if (o.projection == Projection::radial && radial.squaredNorm() > 0) {
    const std::vector<double> t = crossings(leaf, source, radial);
    if (!t.empty()) {
      // The crossing nearest to the vertex: the only one when the next leaf is star-shaped about the source.
      const double best = *std::min_element(t.begin(), t.end(), [](double a, double b) {
        return std::abs(a - 1.0) < std::abs(b - 1.0);
      });
      return source + best * radial;
    }
  }
  if (o.projection == Projection::normal_ray && normal.squaredNorm() > 0) {
    // A vertex already inside the next leaf (the leaves touch there) moves outward to reach it.
    const Vec3 dir = leaf.inside(v) ? normal : Vec3(-normal);
    const TriangleBvh::Hit hit = leaf.first_hit(v, dir);
    if (hit.face >= 0 && hit.t <= o.max_ray_factor * closest.distance + eps) return v + hit.t * dir;
  }
  *fallback = true;
  return closest.point;
}

// The point of the plane through `v` (normal `n`) that lies farthest inside every half-plane "left of the
// opposite edge" of v's incident triangles, when that set (the kernel of v's one-ring seen along n) is not
// empty: there all of v's triangles face along n, as well-shaped as the ring allows (the Chebyshev centre of
// the kernel). A tiny linear programme, solved by trying every triple of constraints: O(valence^4), so a
// vertex of a very large fan (above kMaxValence) is left to the centroid rule.
std::optional<Vec3> kernel_centre(const SurfaceMesh& m, int v, const std::vector<int>& faces_of_v, const Vec3& n) {
  constexpr std::size_t kMaxValence = 24;
  if (faces_of_v.size() > kMaxValence) return std::nullopt;
  const Vec3 e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  const Vec3& o = m.vertices[v];
  struct Row {
    double ax, ay, at, b;  // ax x + ay y + at t >= b
  };
  std::vector<Row> rows;
  for (int f : faces_of_v) {
    const Face& t = m.faces[f];
    const int k = t[0] == v ? 0 : t[1] == v ? 1 : 2;
    const Vec3 a3 = m.vertices[t[(k + 1) % 3]] - o, b3 = m.vertices[t[(k + 2) % 3]] - o;
    const double ax = a3.dot(e1), ay = a3.dot(e2), dx = b3.dot(e1) - ax, dy = b3.dot(e2) - ay;
    const double len = std::hypot(dx, dy);
    if (len == 0) return std::nullopt;
    // (q - a) x d <= 0 means q is left of a -> b: -dy qx + dx qy - len t >= -dy ax + dx ay.
    rows.push_back({-dy, dx, -len, -dy * ax + dx * ay});
  }
  double best_t = 0;
  std::optional<Vec3> best;
  const int r = int(rows.size());
  for (int i = 0; i < r; ++i)
    for (int j = i + 1; j < r; ++j)
      for (int k = j + 1; k < r; ++k) {
        Eigen::Matrix3d A;
        Eigen::Vector3d b;
        for (int q = 0; q < 3; ++q) {
          const Row& w = rows[q == 0 ? i : q == 1 ? j : k];
          A.row(q) << w.ax, w.ay, w.at;
          b(q) = w.b;
        }
        if (std::abs(A.determinant()) < 1e-300) continue;
        const Eigen::Vector3d x = A.partialPivLu().solve(b);
        if (!(x(2) > best_t)) continue;
        bool feasible = true;
        for (const Row& w : rows) feasible &= w.ax * x(0) + w.ay * x(1) + w.at * x(2) >= w.b - 1e-12 * std::abs(w.b);
        if (feasible) {
          best_t = x(2);
          best = o + x(0) * e1 + x(1) * e2;
        }
      }
  return best;
}

// Local untangling, vertex after vertex on a region that grows by one ring per round around the flipped or
// degenerate triangles: a vertex whose one-ring has a kernel (seen along the leaf's normal) moves towards its
// centre, which unfolds all of its triangles at once; otherwise towards its neighbours' centroid in the leaf's
// tangent plane. Either way it is snapped back onto the leaf.
int untangle(SurfaceMesh& m, const TriangleBvh& leaf, const std::vector<std::vector<int>>& nb,
             const std::vector<std::vector<int>>& vf, const SameTriangulationOptions& o, double min_area,
             FaceCheck& check) {
  std::vector<char> moved(m.vertices.size(), 0);
  for (int round = 0; round < o.untangle_rounds && (check.flipped + check.degenerate) > 0; ++round) {
    std::vector<char> region(m.vertices.size(), 0);
    for (size_t f = 0; f < m.faces.size(); ++f) {
      if (check.bad[f]) {
        for (int v : m.faces[f]) region[v] = 1;
      }
    }
    for (int ring = 0; ring <= round; ++ring) grow_by_one_ring(region, nb);
    for (size_t v = 0; v < m.vertices.size(); ++v) {
      if (!region[v] || nb[v].empty()) continue;
      const TriangleBvh::Closest here = leaf.closest(m.vertices[v]);
      const Vec3& n = leaf.face_normal(here.face);
      const bool on_bad = std::any_of(vf[v].begin(), vf[v].end(), [&](int f) { return check.bad[f] != 0; });
      Vec3 target;
      std::optional<Vec3> c;
      if (on_bad && (c = kernel_centre(m, int(v), vf[v], n))) {
        target = *c;
      } else {
        target = Vec3::Zero();
        for (int w : nb[v]) target += m.vertices[w];
        target /= double(nb[v].size());
      }
      Vec3 d = target - m.vertices[v];
      d -= d.dot(n) * n;
      m.vertices[v] = leaf.closest(m.vertices[v] + o.untangle_step * d).point;
      moved[v] = 1;
    }
    check = check_faces(m, leaf, min_area);
  }
  return int(std::count(moved.begin(), moved.end(), 1));
}

// Pulls the vertices of the projected leaf that cross the previous one back inside it (leaves/pull_back.hpp).
void contain(SurfaceMesh& inner, const SurfaceMesh& outer, const std::vector<std::vector<int>>& nb,
             const SameTriangulationOptions& o, double diag, LeafFit& fit) {
  const PullBack p = pull_back_inside(inner, outer, nb, o.containment_rounds, o.containment_depth * diag);
  fit.contained_vertices = p.moved_vertices;
  fit.containment_move = p.largest_move / diag;
}

SurfaceMesh blend(const SurfaceMesh& a, const SurfaceMesh& b, double s) {
  SurfaceMesh m;
  m.faces = a.faces;
  m.vertices.resize(a.vertices.size());
  for (size_t i = 0; i < a.vertices.size(); ++i) m.vertices[i] = (1 - s) * a.vertices[i] + s * b.vertices[i];
  return m;
}

}  // namespace

SameTriangulation project_same_triangulation(const SurfaceMesh& input,
                                             const std::vector<SurfaceMesh>& leaves_outer_to_inner,
                                             const Vec3& injection_point, const SameTriangulationOptions& o,
                                             const std::vector<int>& kept_in) {
  if (input.empty()) throw InvalidInput("same triangulation: the input mesh has no faces");
  if (leaves_outer_to_inner.empty()) throw InvalidInput("same triangulation: no leaves");
  if (o.max_ray_factor <= 0 || o.untangle_rounds < 0 || o.untangle_step <= 0 || o.untangle_step > 1 ||
      o.degenerate_area < 0 || o.fit_samples < 0 || o.containment_rounds < 0 || !(o.containment_depth > 0)) {
    throw UsageError("same triangulation: invalid options");
  }
  std::vector<int> kept = kept_in;
  if (kept.empty()) {
    for (int k = 0; k < int(leaves_outer_to_inner.size()); ++k) kept.push_back(k);
  }
  if (kept.front() != 0 || kept.back() >= int(leaves_outer_to_inner.size()) ||
      !std::is_sorted(kept.begin(), kept.end()) ||
      std::adjacent_find(kept.begin(), kept.end()) != kept.end()) {
    throw UsageError("same triangulation: the kept leaves must be increasing indices from 0");
  }
  SameTriangulation out;
  const double diag = bounding_box(input).diagonal();
  const double min_area = o.degenerate_area * surface_area(input) / double(input.faces.size());
  const double eps = 1e-9 * diag;
  const auto nb = vertex_neighbours(input);
  std::vector<std::vector<int>> vf(input.vertices.size());
  for (int f = 0; f < int(input.faces.size()); ++f)
    for (int v : input.faces[f]) vf[v].push_back(f);

  out.leaves.push_back(input);
  out.fit.emplace_back();
  SurfaceMesh prev = input;
  std::size_t next_kept = 1;
  for (int k = 1; k <= kept.back(); ++k) {
    if (leaves_outer_to_inner[k].empty()) {
      throw InvalidInput("same triangulation: leaf " + std::to_string(k) + " has no faces");
    }
    if (o.interrupter) check_interrupt(*o.interrupter, "the same triangulation", 100 * k / (kept.back() + 1));
    ScopedTimer timer(out.stats, "same_triangulation_projection");
    const TriangleBvh leaf(leaves_outer_to_inner[k]);
    const std::vector<Vec3> normals = vertex_normals(prev);
    SurfaceMesh next;
    next.faces = input.faces;
    next.vertices.resize(prev.vertices.size());
    LeafFit fit;
    for (size_t v = 0; v < prev.vertices.size(); ++v) {
      bool fallback = false;
      next.vertices[v] = project_vertex(prev.vertices[v], normals[v], leaf, injection_point, o, eps, &fallback);
      fit.ray_fallbacks += fallback;
    }
    FaceCheck check = check_faces(next, leaf, min_area);
    if (o.untangle_rounds > 0) fit.untangled_vertices = untangle(next, leaf, nb, vf, o, min_area, check);
    if (o.containment_rounds > 0) {
      contain(next, prev, nb, o, diag, fit);
      if (fit.contained_vertices > 0) check = check_faces(next, leaf, min_area);
    }
    fit.flipped = check.flipped;
    fit.degenerate = check.degenerate;
    prev = std::move(next);
    if (next_kept < kept.size() && kept[next_kept] == k) {
      out.leaves.push_back(prev);
      out.fit.push_back(fit);
      ++next_kept;
    }
  }
  if (o.fit_samples > 0) {
    ScopedTimer timer(out.stats, "same_triangulation_fit");
    DistanceOptions d;
    d.samples = o.fit_samples;
    d.interrupter = o.interrupter;
    for (size_t i = 1; i < out.leaves.size(); ++i) {
      const SurfaceDistance s = surface_distance(out.leaves[i], leaves_outer_to_inner[kept[i]], d);
      out.fit[i].max_distance = s.hausdorff / diag;
      out.fit[i].mean_distance = s.mean / diag;
    }
  }
  if (o.check_nesting) {
    ScopedTimer timer(out.stats, "same_triangulation_nesting");
    for (size_t k = 0; k + 1 < out.leaves.size(); ++k) {
      if (!is_nested(out.leaves[k], out.leaves[k + 1])) out.non_nested.push_back(int(k));
    }
    out.nesting_violations = int(out.non_nested.size());
  }
  return out;
}

std::vector<LeafFit> contain_sequence(std::vector<SurfaceMesh>& leaves, const SameTriangulationOptions& o) {
  std::vector<LeafFit> fit(leaves.size());
  if (leaves.size() < 2 || o.containment_rounds <= 0) return fit;
  for (const SurfaceMesh& m : leaves) {
    if (m.faces != leaves.front().faces) throw InvalidInput("contain sequence: the leaves do not share faces");
  }
  const double diag = bounding_box(leaves.front()).diagonal();
  const auto nb = vertex_neighbours(leaves.front());
  for (size_t k = 1; k < leaves.size(); ++k) contain(leaves[k], leaves[k - 1], nb, o, diag, fit[k]);
  return fit;
}

std::vector<double> volume_fractions(const std::vector<SurfaceMesh>& leaves) {
  std::vector<double> f;
  if (leaves.empty()) return f;
  const double v0 = enclosed_volume(leaves.front());
  for (const SurfaceMesh& m : leaves) f.push_back(enclosed_volume(m) / v0);
  return f;
}

std::vector<SurfaceMesh> resample_by_volume_fraction(const std::vector<SurfaceMesh>& leaves,
                                                     const std::vector<double>& fractions) {
  if (leaves.empty()) throw UsageError("resample by volume: no leaves");
  const std::vector<double> have = volume_fractions(leaves);
  const double v0 = enclosed_volume(leaves.front());
  std::vector<SurfaceMesh> out;
  for (double f : fractions) {
    // The flow's volumes decrease leaf after leaf; the tolerance absorbs rounding at both ends.
    if (!(f <= 1.0 + 1e-12 && f >= have.back() - 1e-12)) {
      throw UsageError("resample by volume: fraction " + std::to_string(f) + " outside [" +
                       std::to_string(have.back()) + ", 1]");
    }
    size_t k = 0;
    while (k + 2 < have.size() && have[k + 1] > f) ++k;
    if (leaves.size() == 1 || f >= have[k]) {
      out.push_back(leaves[k]);
      continue;
    }
    if (f <= have[k + 1]) {
      out.push_back(leaves[k + 1]);
      continue;
    }
    double lo = 0, hi = 1;
    for (int it = 0; it < 50; ++it) {
      const double mid = 0.5 * (lo + hi);
      (enclosed_volume(blend(leaves[k], leaves[k + 1], mid)) / v0 > f ? lo : hi) = mid;
    }
    out.push_back(blend(leaves[k], leaves[k + 1], 0.5 * (lo + hi)));
  }
  return out;
}

std::vector<double> even_fractions(int count, double last) {
  if (count < 1 || !(last > 0 && last <= 1)) throw UsageError("even fractions: need count >= 1 and 0 < last <= 1");
  if (count == 1) return {1.0};
  std::vector<double> f(count);
  for (int i = 0; i < count; ++i) f[i] = 1.0 - (1.0 - last) * i / (count - 1);
  f.back() = last;
  return f;
}

TextureCoords texture_for_folder(const TextureCoords& input_uv, const std::filesystem::path& input_dir,
                                 const std::filesystem::path& out_dir) {
  TextureCoords t = input_uv;
  if (t.material_library.empty()) return t;
  namespace fs = std::filesystem;
  const fs::path mtl = fs::weakly_canonical(fs::absolute(input_dir / t.material_library));
  const fs::path rel = mtl.lexically_relative(fs::weakly_canonical(fs::absolute(out_dir)));
  t.material_library = (rel.empty() ? mtl : rel).generic_string();
  return t;
}

}  // namespace foliate
