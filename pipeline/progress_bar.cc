#include "pipeline/progress_bar.h"

#include <cstdio>

namespace proca {

ProgressBar::ProgressBar(std::ostream& out, std::string label, std::string unit, bool interactive)
    : out_(out),
      label_(std::move(label)),
      unit_(std::move(unit)),
      interactive_(interactive),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

std::string ProgressBar::Line(std::size_t done, std::size_t total) const {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0;
  const double frac = total > 0 ? static_cast<double>(done) / total : 1;
  constexpr int kWidth = 28;
  std::string bar(kWidth, ' ');
  for (int i = 0; i < static_cast<int>(frac * kWidth + 0.5); ++i) bar[i] = '#';
  char buf[256];
  if (done < total && rate > 0) {
    const int eta = static_cast<int>((total - done) / rate + 0.5);
    std::snprintf(buf, sizeof(buf), "%s [%s] %zu/%zu %.1f %s/s ETA %d:%02d", label_.c_str(), bar.c_str(), done,
                  total, rate, unit_.c_str(), eta / 60, eta % 60);
  } else {
    const int secs = static_cast<int>(elapsed + 0.5);
    std::snprintf(buf, sizeof(buf), "%s [%s] %zu/%zu %.1f %s/s in %d:%02d", label_.c_str(), bar.c_str(), done,
                  total, rate, unit_.c_str(), secs / 60, secs % 60);
  }
  return suffix_.empty() ? std::string(buf) : std::string(buf) + "  " + suffix_;
}

void ProgressBar::Update(std::size_t done, std::size_t total) {
  last_done_ = done;
  last_total_ = total;
  const auto now = std::chrono::steady_clock::now();
  if (interactive_) {
    if (done < total && now - last_draw_ < std::chrono::milliseconds(200)) return;
    last_draw_ = now;
    out_ << '\r' << Line(done, total) << "\033[K" << std::flush;
    drawn_ = true;
  } else {
    const int decile = total > 0 ? static_cast<int>(10 * done / total) : 10;
    if (decile == last_decile_) return;
    last_decile_ = decile;
    out_ << Line(done, total) << '\n' << std::flush;
  }
}

void ProgressBar::Finish() {
  if (interactive_) {
    out_ << '\r' << Line(last_done_, last_total_) << "\033[K\n" << std::flush;
  } else if (last_decile_ != 10) {
    out_ << Line(last_done_, last_total_) << '\n' << std::flush;
  }
}

}  // namespace proca
