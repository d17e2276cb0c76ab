#pragma once
// Bounding-volume hierarchies of the mapping stage: boxes (for prism location) and triangles (closest point,
// ray casts, inside tests). Our own small trees rather than CGAL's AABB_tree: they also index the prisms of a
// layered volume, return barycentric coordinates, and keep CGAL out of the mapping stage's compile time.
#include <limits>
#include <vector>

#include "foliate/mesh/measures.hpp"

namespace foliate::detail {

struct Box {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());
  void extend(const Vec3& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void extend(const Box& b) {
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
  }
  bool contains(const Vec3& p) const { return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all(); }
  /// Squared distance from `p` to the box (0 inside).
  double squared_distance(const Vec3& p) const {
    return (lo - p).cwiseMax(p - hi).cwiseMax(0.0).squaredNorm();
  }
};

/// A binary tree over boxes, split at the median of the longest axis of the box centres.
class BoxTree {
 public:
  struct Node {
    Box box;
    int first = 0;  ///< leaf: first index into order(); inner: left child (right child is first + 1)
    int count = 0;  ///< leaf: number of primitives; 0 for an inner node
  };

  BoxTree() = default;
  explicit BoxTree(const std::vector<Box>& boxes);

  const std::vector<Node>& nodes() const { return nodes_; }
  const std::vector<int>& order() const { return order_; }
  bool empty() const { return nodes_.empty(); }

  /// Depth first: a node whose box fails `enter(box)` is skipped, `visit(index)` is called for every box of
  /// a leaf entered, and of two children the left one is entered first where `left_first(left, right)`.
  template <class Enter, class Visit, class LeftFirst>
  void descend(Enter&& enter, Visit&& visit, LeftFirst&& left_first) const {
    if (nodes_.empty()) return;
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes_[stack[--top]];
      if (!enter(n.box)) continue;
      if (n.count > 0) {
        for (int i = n.first; i < n.first + n.count; ++i) visit(order_[i]);
      } else if (left_first(nodes_[n.first].box, nodes_[n.first + 1].box)) {
        stack[top++] = n.first + 1;
        stack[top++] = n.first;
      } else {
        stack[top++] = n.first;
        stack[top++] = n.first + 1;
      }
    }
  }

  /// Calls `f(index)` for every box that contains `p`.
  template <class F>
  void visit_containing(const Vec3& p, F&& f) const {
    descend([&](const Box& b) { return b.contains(p); }, f, [](const Box&, const Box&) { return false; });
  }

 private:
  void build(const std::vector<Box>& boxes, const std::vector<Vec3>& centres, int begin, int end, int depth, int self);
  std::vector<Node> nodes_;
  std::vector<int> order_;
};

class TriangleBvh {
 public:
  struct Closest {
    int face = -1;
    Vec3 point = Vec3::Zero();
    Vec3 barycentric = Vec3::Zero();
    double distance = std::numeric_limits<double>::infinity();
  };
  struct Hit {
    int face = -1;  ///< -1: no hit
    double t = std::numeric_limits<double>::infinity();  ///< origin + t * direction
    Vec3 barycentric = Vec3::Zero();
  };

  TriangleBvh() = default;
  explicit TriangleBvh(SurfaceMesh mesh);

  const SurfaceMesh& mesh() const { return mesh_; }
  /// Unit normal of face `f` (zero for a degenerate face).
  const Vec3& face_normal(int f) const { return normals_[f]; }

  Closest closest(const Vec3& p) const;
  /// The hit with the smallest t in (t_min, t_max) of the ray origin + t * direction. `slack` widens each
  /// triangle by that much in barycentric coordinates, so a ray through an edge or a vertex never slips
  /// between the triangles around it.
  Hit first_hit(const Vec3& origin, const Vec3& direction, double t_min = 0.0,
                double t_max = std::numeric_limits<double>::infinity(), double slack = 1e-9) const;
  /// Every hit with t > 0, in no particular order (with `slack`, a hit on an edge may be listed twice).
  std::vector<Hit> all_hits(const Vec3& origin, const Vec3& direction, double slack = 1e-9) const;
  /// Inside the closed mesh: parity of the crossings of three rays in skew directions, majority vote
  /// (one ray through an edge or vertex miscounts; three rarely agree on a wrong answer).
  bool inside(const Vec3& p) const;

 private:
  template <class F>
  void visit_ray(const Vec3& origin, const Vec3& direction, double t_max, F&& f) const;
  SurfaceMesh mesh_;
  std::vector<Vec3> normals_;
  BoxTree tree_;
};

}  // namespace foliate::detail
