// Runs fn(i) for i in [0, n) on `threads` threads. Work is handed out one
// index at a time, so results must not depend on which thread runs what.
// A ParallelFor inside the fn of one that runs on more than one thread
// stays on its caller's thread: the outer loop already keeps the cores
// busy, and more threads than cores only cost switches.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace proca {
namespace parallel_for_internal {
inline thread_local bool inside_worker = false;
}  // namespace parallel_for_internal

template <typename Fn>
void ParallelFor(std::size_t n, int threads, Fn&& fn) {
  threads = parallel_for_internal::inside_worker ? 1 : std::max(1, std::min<int>(threads, static_cast<int>(n)));
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto worker = [&] {
    const bool was_inside = parallel_for_internal::inside_worker;
    parallel_for_internal::inside_worker = was_inside || threads > 1;
    while (true) {
      const std::size_t i = next++;
      if (i >= n) break;
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = n;  // stop handing out work
      }
    }
    parallel_for_internal::inside_worker = was_inside;
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace proca
