#include "foliate/mapping/detail/triangle_bvh.hpp"

#include <algorithm>
#include <numeric>

namespace foliate::detail {
namespace {

constexpr int kLeafSize = 4;

// Moeller-Trumbore; returns t (infinity on a miss) and the barycentric coordinates of the hit.
double intersect_ray_triangle(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c,
                              double slack, Vec3* bary) {
  const Vec3 e1 = b - a, e2 = c - a;
  const Vec3 pv = d.cross(e2);
  const double det = e1.dot(pv);
  const double scale = e1.norm() * e2.norm() * d.norm();
  if (std::abs(det) <= 1e-14 * scale) return std::numeric_limits<double>::infinity();
  const double inv = 1.0 / det;
  const Vec3 tv = o - a;
  const double u = tv.dot(pv) * inv;
  if (u < -slack || u > 1.0 + slack) return std::numeric_limits<double>::infinity();
  const Vec3 qv = tv.cross(e1);
  const double v = d.dot(qv) * inv;
  if (v < -slack || u + v > 1.0 + slack) return std::numeric_limits<double>::infinity();
  *bary = Vec3(1.0 - u - v, u, v);
  return e2.dot(qv) * inv;
}

// Slab test: does the ray enter `box` before t_max?
bool ray_hits_box(const Vec3& o, const Vec3& inv_d, const Box& box, double t_max) {
  double t0 = 0.0, t1 = t_max;
  for (int k = 0; k < 3; ++k) {
    double a = (box.lo[k] - o[k]) * inv_d[k], b = (box.hi[k] - o[k]) * inv_d[k];
    if (a > b) std::swap(a, b);
    // NaN (0 * inf) when the origin lies on a slab plane of a parallel ray: treat as inside that slab.
    if (a == a) t0 = std::max(t0, a);
    if (b == b) t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

BoxTree::BoxTree(const std::vector<Box>& boxes) {
  if (boxes.empty()) return;
  order_.resize(boxes.size());
  std::iota(order_.begin(), order_.end(), 0);
  std::vector<Vec3> centres(boxes.size());
  for (size_t i = 0; i < boxes.size(); ++i) centres[i] = 0.5 * (boxes[i].lo + boxes[i].hi);
  nodes_.reserve(2 * boxes.size() / kLeafSize + 2);
  nodes_.emplace_back();
  build(boxes, centres, 0, int(boxes.size()), 0, 0);
}

void BoxTree::build(const std::vector<Box>& boxes, const std::vector<Vec3>& centres, int begin, int end,
                    int depth, int self) {
  Box box, cbox;
  for (int i = begin; i < end; ++i) {
    box.extend(boxes[order_[i]]);
    cbox.extend(centres[order_[i]]);
  }
  nodes_[self].box = box;
  // Depth 60 keeps the traversal stack (128) safe even for degenerate centre sets.
  if (end - begin <= kLeafSize || depth >= 60) {
    nodes_[self].first = begin;
    nodes_[self].count = end - begin;
    return;
  }
  int axis = 0;
  (cbox.hi - cbox.lo).maxCoeff(&axis);
  const int mid = (begin + end) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int a, int b) { return centres[a][axis] < centres[b][axis]; });
  const int left = int(nodes_.size());
  nodes_.emplace_back();
  nodes_.emplace_back();
  nodes_[self].first = left;
  nodes_[self].count = 0;
  build(boxes, centres, begin, mid, depth + 1, left);
  build(boxes, centres, mid, end, depth + 1, left + 1);
}

TriangleBvh::TriangleBvh(SurfaceMesh mesh) : mesh_(std::move(mesh)) {
  std::vector<Box> boxes(mesh_.faces.size());
  normals_.resize(mesh_.faces.size());
  for (size_t f = 0; f < mesh_.faces.size(); ++f) {
    const Vec3 &a = mesh_.vertices[mesh_.faces[f][0]], &b = mesh_.vertices[mesh_.faces[f][1]],
               &c = mesh_.vertices[mesh_.faces[f][2]];
    boxes[f].extend(a);
    boxes[f].extend(b);
    boxes[f].extend(c);
    const Vec3 n = (b - a).cross(c - a);
    const double len = n.norm();
    normals_[f] = len > 0 ? Vec3(n / len) : Vec3::Zero();
  }
  tree_ = BoxTree(boxes);
}

TriangleBvh::Closest TriangleBvh::closest(const Vec3& p) const {
  Closest best;
  if (tree_.empty()) return best;
  double best_d2 = std::numeric_limits<double>::infinity();
  // Nearer child first, pruned by the best squared distance so far.
  tree_.descend([&](const Box& b) { return b.squared_distance(p) < best_d2; },
                [&](int f) {
                  const Face& t = mesh_.faces[f];
                  Vec3 bary = Vec3::Zero();
                  const Vec3 q = closest_point_on_triangle(p, mesh_.vertices[t[0]], mesh_.vertices[t[1]],
                                                           mesh_.vertices[t[2]], &bary);
                  const double d2 = (q - p).squaredNorm();
                  if (d2 < best_d2) {
                    best_d2 = d2;
                    best.face = f;
                    best.point = q;
                    best.barycentric = bary;
                  }
                },
                [&](const Box& l, const Box& r) { return l.squared_distance(p) < r.squared_distance(p); });
  best.distance = std::sqrt(best_d2);
  return best;
}

template <class F>
void TriangleBvh::visit_ray(const Vec3& origin, const Vec3& direction, double t_max, F&& f) const {
  const Vec3 inv_d = direction.cwiseInverse();
  tree_.descend([&](const Box& b) { return ray_hits_box(origin, inv_d, b, t_max); }, f,
                [](const Box&, const Box&) { return false; });
}

TriangleBvh::Hit TriangleBvh::first_hit(const Vec3& origin, const Vec3& direction, double t_min,
                                        double t_max, double slack) const {
  Hit best;
  visit_ray(origin, direction, t_max, [&](int f) {
    const Face& t = mesh_.faces[f];
    Vec3 bary = Vec3::Zero();
    const double s = intersect_ray_triangle(origin, direction, mesh_.vertices[t[0]], mesh_.vertices[t[1]],
                                            mesh_.vertices[t[2]], slack, &bary);
    if (s > t_min && s < t_max && s < best.t) {
      best.t = s;
      best.face = f;
      best.barycentric = bary;
    }
  });
  return best;
}

std::vector<TriangleBvh::Hit> TriangleBvh::all_hits(const Vec3& origin, const Vec3& direction, double slack) const {
  std::vector<Hit> hits;
  visit_ray(origin, direction, std::numeric_limits<double>::infinity(), [&](int f) {
    const Face& t = mesh_.faces[f];
    Vec3 bary = Vec3::Zero();
    const double s = intersect_ray_triangle(origin, direction, mesh_.vertices[t[0]], mesh_.vertices[t[1]],
                                            mesh_.vertices[t[2]], slack, &bary);
    if (s > 0 && s < std::numeric_limits<double>::infinity()) hits.push_back({f, s, bary});
  });
  return hits;
}

bool TriangleBvh::inside(const Vec3& p) const {
  // Directions with no rational relation to the axes, so axis-aligned mesh edges are not grazed.
  static const Vec3 dirs[3] = {Vec3(0.5773, 0.6189, 0.5328).normalized(), Vec3(-0.7071, 0.2113, 0.6749).normalized(),
                               Vec3(0.1361, -0.8819, -0.4514).normalized()};
  int votes = 0;
  for (const Vec3& d : dirs) votes += all_hits(p, d, 0.0).size() % 2;
  return votes >= 2;
}

}  // namespace foliate::detail
