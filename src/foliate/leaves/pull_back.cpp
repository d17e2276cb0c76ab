#include "foliate/leaves/pull_back.hpp"

#include <algorithm>
#include <limits>

#include "foliate/mesh/measures.hpp"
#include "foliate/metrics/nesting.hpp"

namespace foliate {

PullBack pull_back_inside(SurfaceMesh& inner, const SurfaceMesh& outer, const std::vector<std::vector<int>>& nb,
                          int rounds, double depth) {
  // Past the last round (everything involved already at s = 0) the rings around the crossings follow.
  constexpr int kRingRounds = 3;
  const SurfaceMesh raw = inner;
  std::vector<char> fold;
  const std::vector<Vec3> dir = offset_directions(outer, fold);
  std::vector<double> s(inner.vertices.size(), 1.0);
  // The state with the fewest defects: where a fold of the previous mesh cannot be cleared, spreading the
  // pull-back over more rings only costs fit.
  std::vector<Vec3> best = inner.vertices;
  size_t best_count = std::numeric_limits<size_t>::max();
  for (int round = 0; round <= rounds + kRingRounds; ++round) {
    const NestingCheck d = check_nesting(outer, inner, {0, true});
    const size_t count = d.outside_vertices.size() + d.crossing_faces.size();
    if (count < best_count) {
      best_count = count;
      best = inner.vertices;
    }
    if (count == 0) break;
    std::vector<char> involved(inner.vertices.size(), 0);
    for (int f : d.crossing_faces)
      for (int v : inner.faces[f]) involved[v] = 1;
    for (int v : d.outside_vertices) involved[v] = 1;
    for (int ring = 0; ring < round - rounds; ++ring) grow_by_one_ring(involved, nb);
    for (size_t v = 0; v < inner.vertices.size(); ++v) {
      if (!involved[v] || fold[v]) continue;
      s[v] = round + 1 >= rounds ? 0.0 : 0.5 * s[v];
      inner.vertices[v] = s[v] * raw.vertices[v] + (1 - s[v]) * (outer.vertices[v] - depth * dir[v]);
    }
  }
  inner.vertices = best;
  PullBack out;
  for (size_t v = 0; v < inner.vertices.size(); ++v) {
    if (inner.vertices[v] == raw.vertices[v]) continue;
    ++out.moved_vertices;
    out.largest_move = std::max(out.largest_move, (inner.vertices[v] - raw.vertices[v]).norm());
  }
  return out;
}

}  // namespace foliate
