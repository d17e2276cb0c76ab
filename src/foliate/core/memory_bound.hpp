#pragma once
// A bound on the process's resident memory, enforced through the interrupter: every stage already answers an
// interruption within about a second, so a run over the bound stops there and keeps the leaves so far,
// instead of being killed by the kernel (docs/architecture.md, "Resource bounds").
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "foliate/core/progress.hpp"

namespace foliate {

/// Resident set size of this process in MiB (from /proc/self/statm), 0 when unknown.
double current_rss_mb();

/// Forwards `inner`, and also asks to stop once the process's resident memory exceeds `max_mb`: a watcher
/// thread samples it every 10 ms, and the stages' polls (and Mesh_3's stop flag, through its own watcher) see
/// the raised flag. The resident size is what a cgroup's limit and the OOM killer count; the address space
/// (RLIMIT_AS) is not, as TBB and OpenVDB reserve far more of it than they touch. max_mb <= 0 bounds nothing
/// and starts no thread. Thread-safe, as Interrupter requires.
class MemoryBoundInterrupter : public Interrupter {
 public:
  MemoryBoundInterrupter(Interrupter& inner, double max_mb);
  ~MemoryBoundInterrupter() override;
  MemoryBoundInterrupter(const MemoryBoundInterrupter&) = delete;
  MemoryBoundInterrupter& operator=(const MemoryBoundInterrupter&) = delete;

  void start(const char* name) override { inner_.start(name); }
  void end() override { inner_.end(); }
  bool wasInterrupted(int percent = -1) override {
    return exceeded_.load(std::memory_order_relaxed) || inner_.wasInterrupted(percent);
  }
  /// Whether a sample exceeded the bound; the largest resident size sampled, in MiB; the bound.
  bool exceeded() const { return exceeded_.load(std::memory_order_relaxed); }
  double peak_mb() const { return peak_mb_.load(std::memory_order_relaxed); }
  double max_mb() const { return max_mb_; }

 private:
  void watch();

  Interrupter& inner_;
  const double max_mb_;
  std::atomic<bool> exceeded_{false};
  std::atomic<double> peak_mb_{0.0};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace foliate
