#include "foliate/mapping/volume_map.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "foliate/core/errors.hpp"
#include "foliate/mapping/detail/triangle_bvh.hpp"
#include "foliate/mesh/measures.hpp"

namespace foliate {
namespace {

using detail::Box;
using detail::BoxTree;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Tolerance on barycentric coordinates and t: points on a shared prism face belong to both prisms.
constexpr double kTol = 1e-9;

double det3(const Vec3& a, const Vec3& b, const Vec3& c) { return a.dot(b.cross(c)); }

// Real roots in [lo, hi] of c0 + c1 t + c2 t^2 + c3 t^3: bisection on the monotone pieces between the roots of
// the derivative. Robust to the near-degenerate cases of thin prisms (leading coefficients near zero).
std::vector<double> cubic_roots(double c0, double c1, double c2, double c3, double lo, double hi) {
  const double scale = std::max({std::abs(c0), std::abs(c1), std::abs(c2), std::abs(c3)});
  std::vector<double> roots;
  if (scale == 0) return roots;
  c0 /= scale, c1 /= scale, c2 /= scale, c3 /= scale;
  auto f = [&](double t) { return ((c3 * t + c2) * t + c1) * t + c0; };
  std::vector<double> cuts{lo};
  // Derivative 3 c3 t^2 + 2 c2 t + c1.
  const double a = 3 * c3, b = 2 * c2, c = c1;
  if (std::abs(a) > 1e-14) {
    const double disc = b * b - 4 * a * c;
    if (disc > 0) {
      const double sq = std::sqrt(disc);
      const double q = -0.5 * (b + std::copysign(sq, b));
      for (double r : {q / a, q != 0 ? c / q : kNaN}) {
        if (r > lo && r < hi) cuts.push_back(r);
      }
    }
  } else if (std::abs(b) > 1e-14) {
    const double r = -c / b;
    if (r > lo && r < hi) cuts.push_back(r);
  }
  std::sort(cuts.begin(), cuts.end());
  cuts.push_back(hi);
  for (size_t i = 0; i + 1 < cuts.size(); ++i) {
    double x0 = cuts[i], x1 = cuts[i + 1];
    double f0 = f(x0), f1 = f(x1);
    if (f0 == 0) {
      roots.push_back(x0);
      continue;
    }
    if (f0 * f1 > 0) continue;
    for (int it = 0; it < 60 && x1 - x0 > 1e-15; ++it) {
      const double m = 0.5 * (x0 + x1), fm = f(m);
      if ((fm < 0) == (f0 < 0)) {
        x0 = m;
        f0 = fm;
      } else {
        x1 = m;
      }
    }
    roots.push_back(0.5 * (x0 + x1));
  }
  return roots;
}

// Barycentric coordinates of p in the plane of triangle (a, b, c) (p assumed in that plane).
Vec3 barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (n2 == 0) return Vec3::Constant(kNaN);
  return Vec3((b - p).cross(c - p).dot(n), (c - p).cross(a - p).dot(n), (a - p).cross(b - p).dot(n)) / n2;
}

}  // namespace

struct LayeredVolume::Impl {
  std::vector<SurfaceMesh> leaves;
  Vec3 source = Vec3::Zero();
  detail::TriangleBvh outer;
  BoxTree prisms;  ///< index layer * faces + face
  int faces = 0;
};

LayeredVolume::LayeredVolume(std::vector<SurfaceMesh> leaves, const Vec3& injection_point)
    : impl_(std::make_unique<Impl>()) {
  if (leaves.empty() || leaves.front().empty()) throw InvalidInput("layered volume: no leaves");
  for (const SurfaceMesh& m : leaves) {
    if (m.faces != leaves.front().faces || m.vertices.size() != leaves.front().vertices.size()) {
      throw InvalidInput("layered volume: the leaves do not share one triangulation");
    }
  }
  Impl& d = *impl_;
  d.leaves = std::move(leaves);
  d.source = injection_point;
  d.outer = detail::TriangleBvh(d.leaves.front());
  d.faces = int(d.leaves.front().faces.size());
  const double pad = 1e-9 * bounding_box(d.leaves.front()).diagonal();
  const int n = int(d.leaves.size());
  std::vector<Box> boxes(size_t(n) * d.faces);
  for (int k = 0; k < n; ++k) {
    for (int f = 0; f < d.faces; ++f) {
      Box& b = boxes[size_t(k) * d.faces + f];
      for (int v : d.leaves[k].faces[f]) {
        b.extend(d.leaves[k].vertices[v]);
        // Layers are bounded by ruled (bilinear) side faces: the convex hull of the corners contains them.
        b.extend(k + 1 < n ? d.leaves[k + 1].vertices[v] : d.source);
      }
      b.lo.array() -= pad;
      b.hi.array() += pad;
    }
  }
  d.prisms = BoxTree(boxes);
}

LayeredVolume::~LayeredVolume() = default;
LayeredVolume::LayeredVolume(LayeredVolume&&) noexcept = default;
LayeredVolume& LayeredVolume::operator=(LayeredVolume&&) noexcept = default;

int LayeredVolume::leaf_count() const { return int(impl_->leaves.size()); }
const std::vector<SurfaceMesh>& LayeredVolume::leaves() const { return impl_->leaves; }
const Vec3& LayeredVolume::injection_point() const { return impl_->source; }
bool LayeredVolume::inside(const Vec3& p) const { return impl_->outer.inside(p); }

std::optional<LeafCoordinates> LayeredVolume::locate(const Vec3& p, std::string* reason, bool* ambiguous) const {
  const Impl& d = *impl_;
  const int n = int(d.leaves.size());
  if (ambiguous) *ambiguous = false;
  if (p == d.source) return LeafCoordinates{n - 1, 0, Vec3::Constant(1.0 / 3.0), 1.0};

  // Where a folded layer's prisms overlap, p has several leaf parameters (layer + t); the smallest is where
  // the front passes it first, as the arrival time does, and it gives a point of a leaf that leaf's own
  // coordinates. Equal parameters (a shared face) go to the most interior candidate.
  std::optional<LeafCoordinates> best;
  double best_score = -std::numeric_limits<double>::infinity();
  double best_parameter = std::numeric_limits<double>::infinity();
  int interior = 0;  // candidates strictly inside their prism
  auto consider = [&](const LeafCoordinates& c) {
    const double score = std::min({c.barycentric.minCoeff(), c.t, 1.0 - c.t});
    if (score < -kTol) return;
    if (score > 1e-7) ++interior;
    const double parameter = c.layer + c.t;
    if (parameter < best_parameter - kTol || (parameter <= best_parameter + kTol && score > best_score)) {
      best_score = score;
      best_parameter = parameter;
      best = c;
    }
  };
  d.prisms.visit_containing(p, [&](int index) {
    const int layer = index / d.faces, f = index % d.faces;
    const Face& face = d.leaves[layer].faces[f];
    const SurfaceMesh& top = d.leaves[layer];
    if (layer + 1 < n) {
      const SurfaceMesh& bottom = d.leaves[layer + 1];
      Vec3 e[3], g[3];
      for (int j = 0; j < 3; ++j) {
        e[j] = top.vertices[face[j]] - p;
        g[j] = bottom.vertices[face[j]] - top.vertices[face[j]];
      }
      // p lies on the level-t triangle (1 - t) top + t bottom where det[e_j + t g_j] = 0: a cubic in t.
      const double c0 = det3(e[0], e[1], e[2]);
      const double c1 = det3(g[0], e[1], e[2]) + det3(e[0], g[1], e[2]) + det3(e[0], e[1], g[2]);
      const double c2 = det3(e[0], g[1], g[2]) + det3(g[0], e[1], g[2]) + det3(g[0], g[1], e[2]);
      const double c3 = det3(g[0], g[1], g[2]);
      for (double t : cubic_roots(c0, c1, c2, c3, -kTol, 1 + kTol)) {
        const Vec3 b = barycentric(Vec3::Zero(), e[0] + t * g[0], e[1] + t * g[1], e[2] + t * g[2]);
        if (b.allFinite()) consider(LeafCoordinates{layer, f, b, std::clamp(t, 0.0, 1.0)});
      }
    } else {
      // The cone to the injection point: p - c = sum gamma_j (a_j - c), s = sum gamma_j, t = 1 - s.
      Eigen::Matrix3d m;
      for (int j = 0; j < 3; ++j) m.col(j) = top.vertices[face[j]] - d.source;
      const double det = m.determinant();
      if (std::abs(det) <= 1e-300) return;
      const Vec3 gamma = m.inverse() * (p - d.source);
      const double s = gamma.sum();
      if (s <= 0) return;
      consider(LeafCoordinates{layer, f, gamma / s, std::clamp(1.0 - s, 0.0, 1.0)});
    }
  });
  if (best) {
    if (ambiguous) *ambiguous = interior > 1;
    return best;
  }
  if (reason) *reason = inside(p) ? "not_covered" : "outside";
  return std::nullopt;
}

Vec3 LayeredVolume::evaluate(const LeafCoordinates& c) const {
  const Impl& d = *impl_;
  const int n = int(d.leaves.size());
  if (c.layer < 0 || c.layer >= n || c.face < 0 || c.face >= d.faces) {
    throw UsageError("layered volume: coordinates out of range");
  }
  const Face& face = d.leaves[c.layer].faces[c.face];
  Vec3 p = Vec3::Zero();
  for (int j = 0; j < 3; ++j) {
    const Vec3& top = d.leaves[c.layer].vertices[face[j]];
    const Vec3& bottom = c.layer + 1 < n ? d.leaves[c.layer + 1].vertices[face[j]] : d.source;
    p += c.barycentric[j] * ((1 - c.t) * top + c.t * bottom);
  }
  return p;
}

VolumeMap make_volume_map(const SameTriangulation& a, const Vec3& injection_a, const SameTriangulation& b,
                          const Vec3& injection_b, int leaves) {
  if (leaves < 2) throw UsageError("volume map: at least 2 leaves");
  if (a.leaves.empty() || b.leaves.empty()) throw InvalidInput("volume map: a foliation has no leaves");
  if (a.leaves.front().faces != b.leaves.front().faces) {
    throw InvalidInput("volume map: the two inputs do not have the same connectivity");
  }
  const double last = std::max(volume_fractions(a.leaves).back(), volume_fractions(b.leaves).back());
  if (!(last < 1.0 - 1e-9)) throw InvalidInput("volume map: a foliation has no leaf inside its input");
  std::vector<double> fractions = even_fractions(leaves, last);
  // A blend of two nested leaves lies in the prism layer between them, but where flipped triangles fold the
  // prisms two blends can still cross: the matched leaves are contained once more.
  std::vector<SurfaceMesh> la = resample_by_volume_fraction(a.leaves, fractions);
  std::vector<SurfaceMesh> lb = resample_by_volume_fraction(b.leaves, fractions);
  contain_sequence(la);
  contain_sequence(lb);
  return VolumeMap{LayeredVolume(std::move(la), injection_a), LayeredVolume(std::move(lb), injection_b),
                   std::move(fractions)};
}

MapResult map_points(const LayeredVolume& from, const LayeredVolume& to, const std::vector<Vec3>& points) {
  if (from.leaf_count() != to.leaf_count() || from.leaves().front().faces != to.leaves().front().faces) {
    throw InvalidInput("map points: the two volumes are not matched (leaf count or faces differ)");
  }
  MapResult r;
  r.points.resize(points.size(), Vec3::Constant(kNaN));
  r.leaf_parameter.resize(points.size(), kNaN);
  r.undefined_reason.resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      r.undefined_reason[i] = "not_finite";
      ++r.undefined["not_finite"];
      continue;
    }
    std::string why;
    bool ambiguous = false;
    const std::optional<LeafCoordinates> c = from.locate(points[i], &why, &ambiguous);
    if (!c) {
      r.undefined_reason[i] = why;
      ++r.undefined[why];
      continue;
    }
    r.points[i] = to.evaluate(*c);
    r.leaf_parameter[i] = c->leaf_parameter();
    r.ambiguous += ambiguous;
    r.outside_target += !to.inside(r.points[i]);
  }
  return r;
}

}  // namespace foliate
