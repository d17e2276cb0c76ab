// MemoryBoundInterrupter: the resident-memory watcher behind FoliationOptions::max_memory_mb (--max-memory).
#include <catch2/catch.hpp>

#include <chrono>
#include <cstring>
#include <memory>
#include <thread>

#include "foliate/core/memory_bound.hpp"

using namespace foliate;

namespace {

// Waits up to `limit` for the watcher to raise its flag; the seconds it took, or -1.
double seconds_until_exceeded(MemoryBoundInterrupter& bound, std::chrono::milliseconds limit) {
  const auto begin = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - begin < limit) {
    if (bound.wasInterrupted()) return std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return -1.0;
}

}  // namespace

TEST_CASE("the resident size is read and grows with touched memory", "[core][memory]") {
  const double before = current_rss_mb();
  REQUIRE(before > 1.0);
  const std::size_t bytes = std::size_t(64) << 20;
  std::unique_ptr<char[]> block(new char[bytes]);
  std::memset(block.get(), 1, bytes);  // touched pages are resident; allocated ones need not be
  REQUIRE(current_rss_mb() > before + 60);
  REQUIRE(block[bytes - 1] == 1);
}

TEST_CASE("the memory bound raises the flag once the resident size passes it, and only then", "[core][memory]") {
  FlagInterrupter inner;
  const double base = current_rss_mb();
  MemoryBoundInterrupter bound(inner, base + 48);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // several samples under the bound
  REQUIRE(!bound.wasInterrupted());
  REQUIRE(!bound.exceeded());
  REQUIRE(bound.peak_mb() >= base - 1);  // the watcher samples

  const std::size_t bytes = std::size_t(96) << 20;
  std::unique_ptr<char[]> block(new char[bytes]);
  std::memset(block.get(), 1, bytes);
  const double after = seconds_until_exceeded(bound, std::chrono::milliseconds(2000));
  REQUIRE(after >= 0);
  CHECK(after < 0.5);  // sampled every 10 ms; the margin is for a loaded machine
  REQUIRE(bound.exceeded());
  REQUIRE(bound.peak_mb() > base + 48);
  REQUIRE(!inner.wasInterrupted(-1));  // the bound's flag is its own
  REQUIRE(block[0] == 1);
}

TEST_CASE("without a bound nothing is watched, and the inner interrupter is forwarded", "[core][memory]") {
  FlagInterrupter inner;
  MemoryBoundInterrupter bound(inner, 0.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  REQUIRE(!bound.wasInterrupted());
  REQUIRE(bound.peak_mb() == 0.0);  // no thread sampled
  inner.request();
  REQUIRE(bound.wasInterrupted());
  REQUIRE(!bound.exceeded());
}
