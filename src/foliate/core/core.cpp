#include <fstream>
#include <string>

#include "foliate/core/errors.hpp"
#include "foliate/core/progress.hpp"
#include "foliate/core/stats.hpp"
#include "foliate/core/version.hpp"
#include "git_commit.h"  // generated at build time (src/foliate/core/CMakeLists.txt)

namespace foliate {

void check_interrupt(Interrupter& interrupter, const char* where, int percent) {
  if (interrupter.wasInterrupted(percent)) throw Interrupted(std::string("interrupted during ") + where);
}

void Stats::merge(const Stats& other) {
  for (const auto& [k, v] : other.seconds) seconds[k] += v;
  for (const auto& [k, v] : other.counts) counts[k] += v;
}

double peak_rss_mb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // kB
  }
  return 0.0;
}

const char* version() { return FOLIATE_VERSION_STRING; }
const char* git_commit() { return FOLIATE_GIT_COMMIT; }

}  // namespace foliate
