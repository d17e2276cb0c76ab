#pragma once
// Stage timings and counters. The report and the benchmarks read these; the library never prints.
#include <chrono>
#include <map>
#include <string>

namespace foliate {

struct Stats {
  std::map<std::string, double> seconds;  ///< wall time per stage name, accumulated
  std::map<std::string, double> counts;   ///< counters (solver iterations, tets, ...), accumulated

  void add_seconds(const std::string& stage, double s) { seconds[stage] += s; }
  void add_count(const std::string& name, double n) { counts[name] += n; }
  /// Adds every entry of `other` into this.
  void merge(const Stats& other);
};

/// Adds the wall time of its own lifetime to `stats.seconds[stage]`.
class ScopedTimer {
 public:
  ScopedTimer(Stats& stats, std::string stage)
      : stats_(stats), stage_(std::move(stage)), begin_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() { stats_.add_seconds(stage_, elapsed()); }
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - begin_).count();
  }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  Stats& stats_;
  std::string stage_;
  std::chrono::steady_clock::time_point begin_;
};

/// Peak resident set size of this process in MiB (from /proc/self/status), 0 when unknown.
double peak_rss_mb();

}  // namespace foliate
