// Pose error and accuracy exactly as the long-term localization benchmark
// (Sattler et al. 2018, visuallocalization.net) defines them.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "geometry/pose.h"

namespace proca {

struct PoseError {
  double position_m = 0;    // ||C_est - C_gt|| between camera centres
  double rotation_deg = 0;  // angle of R_gt^T R_est
};

PoseError ComputePoseError(const Pose& estimate, const Pose& ground_truth);

struct AccuracyThreshold {
  double position_m;
  double rotation_deg;
};

// The benchmark's three regimes: fine, medium, coarse.
inline constexpr std::array<AccuracyThreshold, 3> kBenchmarkThresholds = {{
    {0.25, 2.0},
    {0.5, 5.0},
    {5.0, 10.0},
}};

// A query counts at a threshold only if both errors are within it.
bool IsWithin(const PoseError& error, const AccuracyThreshold& threshold);

struct Accuracy {
  std::size_t num_queries = 0;
  // within[i] = queries within kBenchmarkThresholds[i] (or the given ones).
  std::vector<std::size_t> within;
  // Share in [0, 1]; 0 when there are no queries.
  double Fraction(std::size_t i) const;
  // "12.0 / 30.4 / 83.3", percentages as the paper prints them.
  std::string ToString() const;
};

// One entry per query; nullopt is a query without a pose, a failure at every
// threshold.
Accuracy ComputeAccuracy(const std::vector<std::optional<PoseError>>& errors,
                         const std::vector<AccuracyThreshold>& thresholds =
                             {kBenchmarkThresholds.begin(), kBenchmarkThresholds.end()});

}  // namespace proca
