// Cumulative curves, as localization and place-recognition papers plot
// them: the share of queries whose camera centre lies within x metres of
// the truth (x on a log scale), and Recall@K over K.
#pragma once

#include <optional>
#include <vector>

#include "geometry/pose_error.h"

namespace proca {

// Thresholds from `lo` to `hi` (both > 0, both included), `per_decade`
// log-spaced points per factor of ten. Throws InputError for a bad range.
std::vector<double> LogSpacedThresholds(double lo, double hi, int per_decade);

// Per threshold, the share (%) of `errors` whose position error is at most
// it. A query without a pose (nullopt) never counts, so the curve ends at
// the share of queries localized at all.
std::vector<double> CumulativePositionShare(const std::vector<std::optional<PoseError>>& errors,
                                            const std::vector<double>& thresholds_m);

// The position curve's thresholds in proca eval: 0.01 to 100 m, 20 per
// decade, and the benchmark's 0.25, 0.5 and 5 m (84 points).
const std::vector<double>& PositionCurveThresholds();

}  // namespace proca
