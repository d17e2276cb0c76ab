#include "foliate/core/memory_bound.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>

namespace foliate {

double current_rss_mb() {
  // open/read rather than a stream: the watcher calls this 100 times a second.
  const int fd = open("/proc/self/statm", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0.0;
  char buf[128];
  const ssize_t n = read(fd, buf, sizeof buf - 1);
  close(fd);
  if (n <= 0) return 0.0;
  buf[n] = '\0';
  unsigned long long size = 0, resident = 0;
  if (std::sscanf(buf, "%llu %llu", &size, &resident) != 2) return 0.0;
  return double(resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

MemoryBoundInterrupter::MemoryBoundInterrupter(Interrupter& inner, double max_mb) : inner_(inner), max_mb_(max_mb) {
  if (max_mb_ > 0) thread_ = std::thread([this] { watch(); });
}

MemoryBoundInterrupter::~MemoryBoundInterrupter() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void MemoryBoundInterrupter::watch() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!done_) {
    const double rss = current_rss_mb();
    if (rss > peak_mb_.load(std::memory_order_relaxed)) peak_mb_.store(rss, std::memory_order_relaxed);
    if (rss > max_mb_) exceeded_.store(true, std::memory_order_relaxed);
    wake_.wait_for(lock, std::chrono::milliseconds(10));
  }
}

}  // namespace foliate
