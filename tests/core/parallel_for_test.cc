#include "core/parallel_for.h"

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace proca {
namespace {

TEST(ParallelForTest, RunsEveryIndexOnce) {
  std::vector<std::atomic<int>> runs(1000);
  ParallelFor(runs.size(), 4, [&](std::size_t i) { ++runs[i]; });
  for (const std::atomic<int>& r : runs) EXPECT_EQ(r.load(), 1);
  ParallelFor(0, 4, [&](std::size_t) { ADD_FAILURE() << "no index to run"; });
}

TEST(ParallelForTest, AnExceptionReachesTheCaller) {
  EXPECT_THROW(ParallelFor(100, 2,
                           [](std::size_t i) {
                             if (i == 7) throw std::runtime_error("seven");
                           }),
               std::runtime_error);
}

TEST(ParallelForTest, ALoopInsideAParallelLoopStaysOnItsThread) {
  std::atomic<int> off_thread{0};
  ParallelFor(8, 2, [&](std::size_t) {
    const std::thread::id outer = std::this_thread::get_id();
    ParallelFor(16, 2, [&](std::size_t) {
      if (std::this_thread::get_id() != outer) ++off_thread;
    });
  });
  EXPECT_EQ(off_thread.load(), 0);
  // Inside a loop on one thread, the inner loop may still use more.
  std::set<std::thread::id> inner_threads;
  std::mutex mutex;
  ParallelFor(1, 1, [&](std::size_t) {
    ParallelFor(64, 2, [&](std::size_t) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      std::lock_guard<std::mutex> lock(mutex);
      inner_threads.insert(std::this_thread::get_id());
    });
  });
  EXPECT_EQ(inner_threads.size(), 2u);
}

}  // namespace
}  // namespace proca
