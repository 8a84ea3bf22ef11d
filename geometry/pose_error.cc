#include "geometry/pose_error.h"

#include <cmath>
#include <cstdio>

namespace proca {

PoseError ComputePoseError(const Pose& estimate, const Pose& ground_truth) {
  PoseError e;
  e.position_m = (estimate.Center() - ground_truth.Center()).norm();
  // arccos((trace(R_gt^T R_est) - 1) / 2) is the benchmark's formula; the
  // half-angle form below is the same angle but keeps full precision near 0.
  const Eigen::Quaterniond relative = ground_truth.Quaternion().conjugate() * estimate.Quaternion();
  const double angle_rad =
      2.0 * std::atan2(relative.vec().norm(), std::abs(relative.w()));
  e.rotation_deg = angle_rad * 180.0 / M_PI;
  return e;
}

bool IsWithin(const PoseError& error, const AccuracyThreshold& threshold) {
  return error.position_m <= threshold.position_m && error.rotation_deg <= threshold.rotation_deg;
}

double Accuracy::Fraction(std::size_t i) const {
  if (num_queries == 0) return 0.0;
  return static_cast<double>(within.at(i)) / static_cast<double>(num_queries);
}

std::string Accuracy::ToString() const {
  std::string out;
  char buf[32];
  for (std::size_t i = 0; i < within.size(); ++i) {
    std::snprintf(buf, sizeof(buf), "%.1f", 100.0 * Fraction(i));
    if (i > 0) out += " / ";
    out += buf;
  }
  return out;
}

Accuracy ComputeAccuracy(const std::vector<std::optional<PoseError>>& errors,
                         const std::vector<AccuracyThreshold>& thresholds) {
  Accuracy a;
  a.num_queries = errors.size();
  a.within.assign(thresholds.size(), 0);
  for (const std::optional<PoseError>& e : errors) {
    if (!e) continue;
    for (std::size_t i = 0; i < thresholds.size(); ++i) {
      if (IsWithin(*e, thresholds[i])) ++a.within[i];
    }
  }
  return a;
}

}  // namespace proca
