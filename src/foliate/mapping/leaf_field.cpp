#include "foliate/mapping/leaf_field.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "foliate/core/errors.hpp"
#include "foliate/mapping/detail/triangle_bvh.hpp"

namespace foliate {

struct LeafField::Impl {
  std::vector<SurfaceMesh> leaves;
  std::vector<detail::TriangleBvh> trees;
  Vec3 source = Vec3::Zero();
};

LeafField::LeafField(std::vector<SurfaceMesh> leaves, const Vec3& injection_point)
    : impl_(std::make_unique<Impl>()) {
  if (leaves.empty()) throw InvalidInput("leaf field: no leaves");
  for (size_t k = 0; k < leaves.size(); ++k) {
    if (leaves[k].empty()) throw InvalidInput("leaf field: leaf " + std::to_string(k) + " has no faces");
  }
  impl_->source = injection_point;
  for (const SurfaceMesh& m : leaves) impl_->trees.emplace_back(m);
  impl_->leaves = std::move(leaves);
}

LeafField::~LeafField() = default;
LeafField::LeafField(LeafField&&) noexcept = default;
LeafField& LeafField::operator=(LeafField&&) noexcept = default;

int LeafField::leaf_count() const { return int(impl_->leaves.size()); }
const std::vector<SurfaceMesh>& LeafField::leaves() const { return impl_->leaves; }
const Vec3& LeafField::injection_point() const { return impl_->source; }

int LeafField::shell(const Vec3& p) const {
  const auto& trees = impl_->trees;
  if (!trees.front().inside(p)) return -1;
  // Nested leaves: "inside leaf k" holds for k up to the shell and fails after it, so bisect.
  int lo = 0, hi = int(trees.size());
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    (trees[mid].inside(p) ? lo : hi) = mid;
  }
  return lo;
}

double LeafField::leaf_parameter(const Vec3& p) const {
  const int k = shell(p);
  if (k < 0) return std::numeric_limits<double>::quiet_NaN();
  const auto& trees = impl_->trees;
  const int n = int(trees.size());
  if (k + 1 < n) {
    const double d0 = trees[k].closest(p).distance, d1 = trees[k + 1].closest(p).distance;
    return d0 + d1 > 0 ? k + d0 / (d0 + d1) : double(k);
  }
  const Vec3 dir = p - impl_->source;
  if (dir.squaredNorm() == 0) return double(n);
  // The crossing beyond p of the ray from the source: c + t dir with t >= 1, so |p - c| / R = 1 / t.
  const detail::TriangleBvh::Hit hit = trees.back().first_hit(impl_->source, dir, 1.0);
  if (hit.face >= 0) return n - 1.0 / hit.t;
  const double d = trees.back().closest(p).distance;
  return n - 1 + d / (d + dir.norm());
}

double arrival_time(double t, const std::vector<double>& leaf_times) {
  const int n = int(leaf_times.size());
  if (!(t >= 0) || !(t <= n - 1)) return std::numeric_limits<double>::quiet_NaN();
  const int k = std::min(int(t), n - 2);
  if (k < 0) return leaf_times.front();  // a single leaf: only its own points
  return leaf_times[k] + (t - k) * (leaf_times[k + 1] - leaf_times[k]);
}

}  // namespace foliate
