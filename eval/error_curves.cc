#include "eval/error_curves.h"

#include <algorithm>
#include <cmath>

#include "core/input_error.h"

namespace proca {

std::vector<double> LogSpacedThresholds(double lo, double hi, int per_decade) {
  if (!(lo > 0) || !(hi > lo) || per_decade < 1) {
    throw InputError("log-spaced thresholds need 0 < lo < hi and at least one point per decade");
  }
  const double decades = std::log10(hi / lo);
  const int steps = static_cast<int>(std::lround(decades * per_decade));
  std::vector<double> out;
  for (int i = 0; i <= steps; ++i) {
    // Rounded to 4 significant digits so that 0.25 and 0.5 appear as such in
    // the JSON rather than as 0.25118864315095796.
    const double x = lo * std::pow(10.0, decades * i / std::max(steps, 1));
    const double scale = std::pow(10.0, 3 - std::floor(std::log10(x)));
    out.push_back(std::round(x * scale) / scale);
  }
  return out;
}

std::vector<double> CumulativePositionShare(const std::vector<std::optional<PoseError>>& errors,
                                            const std::vector<double>& thresholds_m) {
  std::vector<double> share;
  for (double t : thresholds_m) {
    std::size_t within = 0;
    for (const std::optional<PoseError>& e : errors) within += e && e->position_m <= t;
    share.push_back(errors.empty() ? 0.0 : 100.0 * static_cast<double>(within) / static_cast<double>(errors.size()));
  }
  return share;
}

const std::vector<double>& PositionCurveThresholds() {
  static const std::vector<double> k = [] {
    std::vector<double> t = LogSpacedThresholds(0.01, 100, 20);
    for (const AccuracyThreshold& b : kBenchmarkThresholds) t.push_back(b.position_m);
    std::sort(t.begin(), t.end());
    return t;
  }();
  return k;
}

}  // namespace proca
