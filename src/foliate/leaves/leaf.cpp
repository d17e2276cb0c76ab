#include "foliate/leaves/leaf.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "foliate/mesh/measures.hpp"

namespace foliate {

Leaf extract_leaf(const FlowStep& step, const Frame& frame) {
  Leaf leaf;
  leaf.step = step.step;
  leaf.time = step.time;
  leaf.injected_volume = step.injected_volume;
  leaf.inverted_volume = step.inverted_volume;
  leaf.mesh = from_inverted(step.surface, frame);
  leaf.volume = enclosed_volume(leaf.mesh);
  leaf.genus = genus(leaf.mesh);
  return leaf;
}

std::vector<int> select_leaf_steps(const std::vector<FlowStep>& steps, int count) {
  const int n = int(steps.size());
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  if (count <= 0 || count >= n) return all;
  if (count == 1) return {n - 1};

  // Original enclosed volume per step; the flow makes it decrease (leaves are nested).
  std::vector<double> vol(n);
  for (int i = 0; i < n; ++i) vol[i] = steps[i].original_volume;

  std::vector<int> chosen{0};
  for (int k = 1; k < count - 1; ++k) {
    const double target = vol.front() + (vol.back() - vol.front()) * k / (count - 1);
    int best = -1;
    for (int i = chosen.back() + 1; i < n - 1; ++i) {
      if (best < 0 || std::abs(vol[i] - target) < std::abs(vol[best] - target)) best = i;
    }
    if (best >= 0) chosen.push_back(best);
  }
  chosen.push_back(n - 1);
  chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  return chosen;
}

}  // namespace foliate
