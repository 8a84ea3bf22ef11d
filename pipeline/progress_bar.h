// A progress bar for long stages on stderr: count, rate and ETA. On a
// terminal it redraws one line; otherwise (logs, CI) it prints a line at
// every 10%.
#pragma once

#include <chrono>
#include <cstddef>
#include <ostream>
#include <string>
#include <utility>

namespace proca {

class ProgressBar {
 public:
  ProgressBar(std::ostream& out, std::string label, std::string unit, bool interactive);
  // Thread-compatible, not thread-safe: call from one thread at a time.
  void Update(std::size_t done, std::size_t total);
  void Finish();
  // Text shown after the rate and ETA (e.g. current losses).
  void SetSuffix(std::string suffix) { suffix_ = std::move(suffix); }

 private:
  std::string Line(std::size_t done, std::size_t total) const;

  std::ostream& out_;
  std::string label_, unit_, suffix_;
  bool interactive_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::size_t last_done_ = 0, last_total_ = 0;
  int last_decile_ = -1;
  bool drawn_ = false;
};

}  // namespace proca
