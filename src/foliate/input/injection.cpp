#include "foliate/input/injection.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "foliate/core/errors.hpp"
#include "foliate/mesh/detail/winding_number.hpp"
#include "foliate/mesh/measures.hpp"

namespace foliate {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double squared_distance_to_face(const SurfaceMesh& mesh, const Face& f, const Vec3& p) {
  return (closest_point_on_triangle(p, mesh.vertices[f[0]], mesh.vertices[f[1]], mesh.vertices[f[2]]) - p)
      .squaredNorm();
}

/// Bounding-volume hierarchy over the faces for nearest-distance queries (median split on the longest
/// axis of the centroids; leaves of at most 4 faces).
class FaceTree {
 public:
  explicit FaceTree(const SurfaceMesh& mesh) : mesh_(mesh), order_(mesh.faces.size()) {
    std::iota(order_.begin(), order_.end(), 0);
    centroids_.reserve(mesh.faces.size());
    for (const Face& f : mesh.faces) {
      centroids_.push_back((mesh.vertices[f[0]] + mesh.vertices[f[1]] + mesh.vertices[f[2]]) / 3.0);
    }
    nodes_.reserve(2 * mesh.faces.size() / kLeaf + 2);
    if (!mesh.faces.empty()) build(0, int(order_.size()));
  }

  /// Squared distance from p to the nearest face. With `enough` > 0 the search stops as soon as a face
  /// closer than sqrt(enough) is found and returns that (an upper bound, below `enough`): the grid search
  /// only needs the exact value for points deeper than its current candidates.
  double squared_distance(const Vec3& p, double enough = 0) const {
    double best = kInf;
    if (nodes_.empty()) return best;
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes_[stack[--top]];
      if (node.box.squaredExteriorDistance(p) >= best) continue;
      if (node.left < 0) {
        for (int i = node.begin; i < node.end; ++i)
          best = std::min(best, squared_distance_to_face(mesh_, mesh_.faces[order_[i]], p));
        if (best < enough) return best;
        continue;
      }
      // Push the farther child first so the nearer one is searched first and tightens the bound.
      const double dl = nodes_[node.left].box.squaredExteriorDistance(p);
      const double dr = nodes_[node.right].box.squaredExteriorDistance(p);
      if (dl < dr) {
        stack[top++] = node.right;
        stack[top++] = node.left;
      } else {
        stack[top++] = node.left;
        stack[top++] = node.right;
      }
    }
    return best;
  }

 private:
  static constexpr int kLeaf = 4;
  struct Node {
    Eigen::AlignedBox3d box;
    int left = -1, right = -1, begin = 0, end = 0;
  };

  int build(int begin, int end) {
    const int id = int(nodes_.size());
    nodes_.emplace_back();
    Eigen::AlignedBox3d box, cbox;
    for (int i = begin; i < end; ++i) {
      const Face& f = mesh_.faces[order_[i]];
      for (int v : f) box.extend(mesh_.vertices[v]);
      cbox.extend(centroids_[order_[i]]);
    }
    nodes_[id].box = box;
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    if (end - begin <= kLeaf) return id;
    int axis = 0;
    cbox.sizes().maxCoeff(&axis);
    const int mid = (begin + end) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                     [&](int a, int b) { return centroids_[a][axis] < centroids_[b][axis]; });
    // The depth stays below log2(faces / 4) + 1 thanks to the median split, well inside the query stack.
    const int left = build(begin, mid);
    const int right = build(mid, end);
    nodes_[id].left = left;
    nodes_[id].right = right;
    return id;
  }

  const SurfaceMesh& mesh_;
  std::vector<int> order_;
  std::vector<Vec3> centroids_;
  std::vector<Node> nodes_;
};

/// Inside/outside of the centres of an axis-aligned grid from winding numbers along lines parallel to x.
/// Each face covers a line's (y, z) by a watertight rule: the edge functions are evaluated in one
/// canonical direction per edge (so two faces sharing an edge see exactly opposite values) and exact
/// zeros are broken by the edge direction (top-left rule), so a line through an edge or a vertex is
/// counted exactly once per sheet of surface.
class GridClassifier {
 public:
  GridClassifier(const SurfaceMesh& mesh, const Vec3& origin, const Vec3& step, const Eigen::Vector3i& n)
      : origin_(origin), step_(step), n_(n), crossings_(std::size_t(n[1]) * n[2]) {
    for (std::size_t fi = 0; fi < mesh.faces.size(); ++fi) {
      const Face& f = mesh.faces[fi];
      double ymin = kInf, ymax = -kInf, zmin = kInf, zmax = -kInf;
      for (int v : f) {
        ymin = std::min(ymin, mesh.vertices[v].y());
        ymax = std::max(ymax, mesh.vertices[v].y());
        zmin = std::min(zmin, mesh.vertices[v].z());
        zmax = std::max(zmax, mesh.vertices[v].z());
      }
      const int j0 = std::max(0, int(std::ceil((ymin - origin_.y()) / step_.y() - 0.5)) - 1);
      const int j1 = std::min(n_[1] - 1, int(std::floor((ymax - origin_.y()) / step_.y() - 0.5)) + 1);
      const int k0 = std::max(0, int(std::ceil((zmin - origin_.z()) / step_.z() - 0.5)) - 1);
      const int k1 = std::min(n_[2] - 1, int(std::floor((zmax - origin_.z()) / step_.z() - 0.5)) + 1);
      for (int k = k0; k <= k1; ++k) {
        for (int j = j0; j <= j1; ++j) add_crossing(mesh, f, j, k);
      }
    }
    for (auto& line : crossings_) std::sort(line.begin(), line.end());
  }

  /// Inside flags (nonzero winding) of the n[0] cell centres on line (j, k).
  void classify_line(int j, int k, std::vector<char>& inside) const {
    const auto& line = crossings_[std::size_t(k) * n_[1] + j];
    inside.assign(n_[0], 0);
    std::size_t c = 0;
    int winding = 0;
    for (int i = 0; i < n_[0]; ++i) {
      const double x = origin_.x() + (i + 0.5) * step_.x();
      while (c < line.size() && line[c].first < x) winding += line[c++].second;
      inside[i] = winding != 0;
    }
  }

 private:
  void add_crossing(const SurfaceMesh& mesh, const Face& f, int j, int k) {
    const double py = origin_.y() + (j + 0.5) * step_.y(), pz = origin_.z() + (k + 0.5) * step_.z();
    double e[3];
    int sign = 0;
    for (int s = 0; s < 3; ++s) {
      // Edge s runs from corner s+1 to corner s+2; e[s] is then the weight of corner s.
      int u = f[(s + 1) % 3], v = f[(s + 2) % 3];
      const bool swapped = u > v;
      if (swapped) std::swap(u, v);
      const Vec3 &a = mesh.vertices[u], &b = mesh.vertices[v];
      double value = (b.y() - a.y()) * (pz - a.z()) - (b.z() - a.z()) * (py - a.y());
      if (swapped) value = -value;
      int sg = value > 0 ? 1 : value < 0 ? -1 : 0;
      if (sg == 0) {
        const Vec3 d = mesh.vertices[f[(s + 2) % 3]] - mesh.vertices[f[(s + 1) % 3]];
        sg = (d.y() > 0 || (d.y() == 0 && d.z() > 0)) ? 1 : -1;
      }
      if (s == 0)
        sign = sg;
      else if (sg != sign)
        return;
      e[s] = value;
    }
    const double sum = e[0] + e[1] + e[2];
    if (!(std::abs(sum) > 0)) return;
    const double x =
        (e[0] * mesh.vertices[f[0]].x() + e[1] * mesh.vertices[f[1]].x() + e[2] * mesh.vertices[f[2]].x()) /
        sum;
    crossings_[std::size_t(k) * n_[1] + j].push_back({x, sign});
  }

  Vec3 origin_, step_;
  Eigen::Vector3i n_;
  std::vector<std::vector<std::pair<double, int>>> crossings_;
};

std::string point_str(const Vec3& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.9g, %.9g, %.9g)", p.x(), p.y(), p.z());
  return buf;
}

/// Compass search for a local maximum of the distance to the surface from an inside point `p` at distance
/// `d`. A step shorter than the current distance stays inside the inscribed ball, hence inside the solid.
Vec3 refine(const FaceTree& tree, Vec3 p, double d, double step, double min_step) {
  static const Vec3 dirs[] = {
      Vec3(1, 0, 0),   Vec3(-1, 0, 0),  Vec3(0, 1, 0),  Vec3(0, -1, 0),  Vec3(0, 0, 1),  Vec3(0, 0, -1),
      Vec3(1, 1, 0),   Vec3(1, -1, 0),  Vec3(-1, 1, 0), Vec3(-1, -1, 0), Vec3(1, 0, 1),  Vec3(1, 0, -1),
      Vec3(-1, 0, 1),  Vec3(-1, 0, -1), Vec3(0, 1, 1),  Vec3(0, 1, -1),  Vec3(0, -1, 1), Vec3(0, -1, -1),
      Vec3(1, 1, 1),   Vec3(1, 1, -1),  Vec3(1, -1, 1), Vec3(1, -1, -1), Vec3(-1, 1, 1), Vec3(-1, 1, -1),
      Vec3(-1, -1, 1), Vec3(-1, -1, -1)};
  while (step > min_step) {
    Vec3 best = p;
    double best_d = d;
    for (const Vec3& dir : dirs) {
      const Vec3 move = step * dir.normalized();
      if (move.norm() >= 0.99 * d) continue;
      const Vec3 q = p + move;
      const double dq = std::sqrt(tree.squared_distance(q, best_d * best_d));  // exact when it improves
      if (dq > best_d) {
        best_d = dq;
        best = q;
      }
    }
    if (best_d > d) {
      p = best;
      d = best_d;
    } else {
      step *= 0.5;
    }
  }
  return p;
}

}  // namespace

bool is_inside(const SurfaceMesh& mesh, const Vec3& p) {
  return std::abs(detail::winding_number(mesh.vertices, mesh.faces, p)) > 0.5;
}

double distance_to_surface(const SurfaceMesh& mesh, const Vec3& p) {
  double best = kInf;
  for (const Face& f : mesh.faces) best = std::min(best, squared_distance_to_face(mesh, f, p));
  return std::sqrt(best);
}

Vec3 default_injection_point(const SurfaceMesh& mesh, const InjectionOptions& options) {
  if (mesh.faces.empty()) throw InvalidInput("no injection point: the mesh is empty");
  if (options.grid_resolution < 2) {
    throw UsageError("injection grid resolution " + std::to_string(options.grid_resolution) + " is below 2");
  }
  const BoundingBox box = bounding_box(mesh);
  const Vec3 extent = box.max - box.min;
  if (!(extent.minCoeff() > 0) || !extent.allFinite()) {
    throw InvalidInput("no injection point: the mesh's bounding box " + point_str(box.min) + " to " +
                       point_str(box.max) + " has no interior");
  }
  const FaceTree tree(mesh);
  for (int resolution = options.grid_resolution; resolution <= 4 * options.grid_resolution; resolution *= 2) {
    const double h = extent.maxCoeff() / resolution;
    Eigen::Vector3i n;
    Vec3 step;
    for (int a = 0; a < 3; ++a) {
      n[a] = std::max(1, int(std::ceil(extent[a] / h)));
      step[a] = extent[a] > 0 ? extent[a] / n[a] : h;
    }
    const GridClassifier grid(mesh, box.min, step, n);
    // Keep the few deepest cells: the refinement climbs from each, which guards against a slightly
    // shallower cell lying in the basin of the true maximum.
    constexpr std::size_t kStarts = 4;
    std::vector<std::pair<double, Vec3>> best;
    std::vector<char> inside;
    for (int k = 0; k < n[2]; ++k) {
      for (int j = 0; j < n[1]; ++j) {
        grid.classify_line(j, k, inside);
        for (int i = 0; i < n[0]; ++i) {
          if (!inside[i]) continue;
          const Vec3 p = box.min + Vec3((i + 0.5) * step.x(), (j + 0.5) * step.y(), (k + 0.5) * step.z());
          const double enough = best.size() < kStarts ? 0 : best.back().first * best.back().first;
          const double d = std::sqrt(tree.squared_distance(p, enough));
          if (best.size() < kStarts || d > best.back().first) {
            if (best.size() == kStarts) best.pop_back();
            best.insert(
                std::upper_bound(best.begin(), best.end(), d,
                                 [](double v, const std::pair<double, Vec3>& e) { return v > e.first; }),
                {d, p});
          }
        }
      }
    }
    if (best.empty() || !(best.front().first > 0)) continue;
    Vec3 result = best.front().second;
    double result_d = best.front().first;
    for (const auto& [d, p] : best) {
      const Vec3 q = refine(tree, p, d, 0.5 * step.maxCoeff(), 1e-4 * step.maxCoeff());
      const double dq = std::sqrt(tree.squared_distance(q));
      if (dq > result_d) {
        result = q;
        result_d = dq;
      }
    }
    if (is_inside(mesh, result)) return result;
  }
  throw InvalidInput("no injection point found: no cell of a " + std::to_string(4 * options.grid_resolution) +
                     "-cell grid along the longest side lies inside the mesh (bounding box " +
                     point_str(box.min) + " to " + point_str(box.max) + "); is it a closed solid?");
}

void check_injection_point(const SurfaceMesh& mesh, const Vec3& p) {
  const BoundingBox box = bounding_box(mesh);
  const std::string where = "injection point " + point_str(p);
  const std::string bbox = "the mesh's bounding box is " + point_str(box.min) + " to " + point_str(box.max);
  if (!p.allFinite()) throw InvalidInput(where + " is not finite");
  const double d = distance_to_surface(mesh, p);
  if (d < 1e-6 * box.diagonal()) {
    char distance[32];
    std::snprintf(distance, sizeof distance, "%.3g", d);
    throw InvalidInput(where + " lies on the surface (distance " + distance + " < 1e-6 x diagonal); " + bbox);
  }
  if (!is_inside(mesh, p)) throw InvalidInput(where + " is outside the mesh; " + bbox);
}

}  // namespace foliate
