#include "localization/sequence_prior.h"

#include <algorithm>
#include <cmath>

namespace proca {
namespace {

// Fixes closer in time than this are one frame of the rig, not a velocity.
constexpr double kMinVelocityBaseS = 0.05;

}  // namespace

bool PoseAgreesWithPrior(const PositionPrior& prior, const std::optional<Pose>& predicted, const Pose& pose,
                         int inliers, int min_inliers, bool near_reference, const SequencePriorOptions& options) {
  if (inliers >= 2 * min_inliers && near_reference) return true;
  if ((pose.Center() - prior.centre).norm() > prior.radius_m) return false;
  if (inliers >= min_inliers) return true;
  if (inliers < options.weak_min_inliers || !predicted) return false;
  const double turned_deg = pose.Quaternion().angularDistance(predicted->Quaternion()) * 180 / M_PI;
  return turned_deg <= options.max_rotation_deg;
}

void SequencePrior::AddFix(const std::string& name, const std::string& camera, double time_s, const Pose& pose) {
  // Kept in time order (after fixes of the same time), so that every
  // search below scans only the max_gap_s before a time, not a traversal.
  const auto at = std::upper_bound(fixes_.begin(), fixes_.end(), time_s,
                                   [](double t, const Fix& f) { return t < f.time_s; });
  fixes_.insert(at, {name, camera, time_s, pose});
}

std::pair<std::size_t, std::size_t> SequencePrior::Window(double time_s) const {
  // A second of slack before the gap: the callers apply the exact test.
  const auto from = std::lower_bound(fixes_.begin(), fixes_.end(), time_s - options_.max_gap_s - 1.0,
                                     [](const Fix& f, double t) { return f.time_s < t; });
  const auto to = std::upper_bound(fixes_.begin(), fixes_.end(), time_s,
                                   [](double t, const Fix& f) { return t < f.time_s; });
  return {static_cast<std::size_t>(from - fixes_.begin()), static_cast<std::size_t>(to - fixes_.begin())};
}

const SequencePrior::Fix* SequencePrior::LatestWhere(double time_s,
                                                     const std::function<bool(const Fix&)>& wanted) const {
  const auto [from, to] = Window(time_s);
  const Fix* best = nullptr;
  for (std::size_t i = to; i > from; --i) {
    const Fix& f = fixes_[i - 1];
    if (best != nullptr && f.time_s < best->time_s) break;
    if (time_s - f.time_s > options_.max_gap_s) break;
    // Among fixes of one time the one added first wins (visited last).
    if (wanted(f)) best = &f;
  }
  return best;
}

const SequencePrior::Fix* SequencePrior::Latest(double time_s, const std::string& camera) const {
  return LatestWhere(time_s, [&](const Fix& f) { return camera.empty() || f.camera == camera; });
}

std::optional<Eigen::Vector3d> SequencePrior::Velocity(const Fix& last) const {
  // The latest fix of `to`'s camera (or of any camera) far enough back in
  // time to measure a velocity, within max_gap_s of `last`.
  const auto earlier = [&](const Fix& to, bool same_camera) -> const Fix* {
    return LatestWhere(last.time_s, [&](const Fix& f) {
      return to.time_s - f.time_s >= kMinVelocityBaseS && (!same_camera || f.camera == to.camera);
    });
  };
  const auto between = [](const Fix& a, const Fix& b) -> Eigen::Vector3d {
    return (b.pose.Center() - a.pose.Center()) / (b.time_s - a.time_s);
  };
  // Within one camera first: its own earlier fix, else the latest pair of
  // another camera (the vehicle's velocity, without the rig's baseline).
  if (const Fix* own = earlier(last, true)) return between(*own, last);
  const Fix* other = LatestWhere(last.time_s, [&](const Fix& f) {
    return f.camera != last.camera && earlier(f, true) != nullptr;
  });
  if (other != nullptr) return between(*earlier(*other, true), *other);
  if (const Fix* any = earlier(last, false)) return between(*any, last);
  return std::nullopt;
}

std::optional<PositionPrior> SequencePrior::Predict(double time_s) const {
  const Fix* last = Latest(time_s, "");
  if (last == nullptr) return std::nullopt;
  const double gap = time_s - last->time_s;
  PositionPrior p;
  p.last_fix = last->name;
  if (const std::optional<Eigen::Vector3d> v = Velocity(*last)) {
    p.centre = last->pose.Center() + *v * gap;
    p.radius_m = options_.radius_m + options_.growth_m_per_s * gap;
    p.constant_velocity = true;
  } else {
    p.centre = last->pose.Center();
    p.radius_m = options_.radius_m + options_.max_speed_m_per_s * gap;
  }
  return p;
}

std::optional<Pose> SequencePrior::PredictPose(const std::string& camera, double time_s) const {
  const Fix* last = Latest(time_s, camera);
  if (last == nullptr) return std::nullopt;
  Eigen::Vector3d centre = last->pose.Center();
  if (const std::optional<Eigen::Vector3d> v = Velocity(*last)) centre += *v * (time_s - last->time_s);
  return Pose::FromCenter(last->pose.Quaternion(), centre);
}

}  // namespace proca
