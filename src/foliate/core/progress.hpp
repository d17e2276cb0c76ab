#pragma once
// Progress and interruption for long stages, shaped like openvdb::util::NullInterrupter
// (start / end / wasInterrupted) so the level-set backend can forward it to OpenVDB tools.
#include <atomic>

namespace foliate {

/// Passed by reference to every long stage. The default never interrupts and shows nothing.
class Interrupter {
 public:
  virtual ~Interrupter() = default;
  /// A named stage begins.
  virtual void start(const char* name) {}
  /// The current stage ends.
  virtual void end() {}
  /// Polled inside loops; `percent` is the stage's progress in [0, 100] or -1 when unknown.
  /// Returning true asks the stage to stop by throwing foliate::Interrupted. Stages that wait in a third-party
  /// call (Mesh_3) poll it from a watcher thread: implementations must be thread-safe (FlagInterrupter is).
  virtual bool wasInterrupted(int percent = -1) { return false; }
};

/// Throws foliate::Interrupted when `interrupter` asks to stop; call between units of work.
void check_interrupt(Interrupter& interrupter, const char* where, int percent = -1);

/// An interrupter driven by a flag, for signal handlers (SIGINT sets it) and tests.
class FlagInterrupter : public Interrupter {
 public:
  bool wasInterrupted(int) override { return flag_.load(std::memory_order_relaxed); }
  void request() { flag_.store(true, std::memory_order_relaxed); }

 private:
  std::atomic<bool> flag_{false};
};

}  // namespace foliate
