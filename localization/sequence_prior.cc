#include "localization/sequence_prior.h"

#include <cmath>

namespace proca {
namespace {

// Fixes closer in time than this are one frame of the rig, not a velocity.
constexpr double kMinVelocityBaseS = 0.05;

}  // namespace

bool PoseAgreesWithPrior(const PositionPrior& prior, const std::optional<Pose>& predicted, const Pose& pose,
                         int inliers, int min_inliers, const SequencePriorOptions& options) {
  if (inliers >= 2 * min_inliers) return true;
  if ((pose.Center() - prior.centre).norm() > prior.radius_m) return false;
  if (inliers >= min_inliers) return true;
  if (inliers < options.weak_min_inliers || !predicted) return false;
  const double turned_deg = pose.Quaternion().angularDistance(predicted->Quaternion()) * 180 / M_PI;
  return turned_deg <= options.max_rotation_deg;
}

void SequencePrior::AddFix(const std::string& name, const std::string& camera, double time_s, const Pose& pose) {
  fixes_.push_back({name, camera, time_s, pose});
}

const SequencePrior::Fix* SequencePrior::Latest(double time_s, const std::string& camera) const {
  const Fix* best = nullptr;
  for (const Fix& f : fixes_) {
    if (f.time_s > time_s || time_s - f.time_s > options_.max_gap_s) continue;
    if (!camera.empty() && f.camera != camera) continue;
    if (best == nullptr || f.time_s > best->time_s) best = &f;
  }
  return best;
}

std::optional<Eigen::Vector3d> SequencePrior::Velocity(const Fix& last) const {
  // The latest earlier fix of `to`'s camera (or of any camera), far enough
  // back in time to measure a velocity.
  const auto earlier = [&](const Fix& to, bool same_camera) -> const Fix* {
    const Fix* best = nullptr;
    for (const Fix& f : fixes_) {
      const double dt = to.time_s - f.time_s;
      if (dt < kMinVelocityBaseS || last.time_s - f.time_s > options_.max_gap_s) continue;
      if (same_camera && f.camera != to.camera) continue;
      if (best == nullptr || f.time_s > best->time_s) best = &f;
    }
    return best;
  };
  const auto between = [](const Fix& a, const Fix& b) -> Eigen::Vector3d {
    return (b.pose.Center() - a.pose.Center()) / (b.time_s - a.time_s);
  };
  // Within one camera first: its own earlier fix, else the latest pair of
  // another camera (the vehicle's velocity, without the rig's baseline).
  if (const Fix* own = earlier(last, true)) return between(*own, last);
  const Fix* other_last = nullptr;
  const Fix* other_first = nullptr;
  for (const Fix& f : fixes_) {
    if (f.camera == last.camera || f.time_s > last.time_s || last.time_s - f.time_s > options_.max_gap_s) continue;
    const Fix* e = earlier(f, true);
    if (e != nullptr && (other_last == nullptr || f.time_s > other_last->time_s)) {
      other_last = &f;
      other_first = e;
    }
  }
  if (other_last != nullptr) return between(*other_first, *other_last);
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
