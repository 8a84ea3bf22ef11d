// Wall time since a steady_clock instant, in seconds (stage timings of
// logs and reports).
#pragma once

#include <chrono>

namespace proca {

inline double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace proca
