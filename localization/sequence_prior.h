// A position prior for the next query of a traversal from the ones already
// localized: the vehicle keeps its velocity between frames, so the next
// camera is near the last fix moved by that velocity, within a radius that
// grows with the time since the fix. Causal: only fixes added before a
// prediction are used, so it runs online.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "geometry/pose.h"

namespace proca {

struct SequencePriorOptions {
  double radius_m = 10;           // at no time since the last fix
  double growth_m_per_s = 5;      // radius growth per second since it, with a velocity
  double max_speed_m_per_s = 20;  // without a velocity (one fix): how far the vehicle may have gone
  double max_gap_s = 10;          // older fixes say nothing about now
  // A pose found among the prior's candidates with fewer inliers than the
  // localizer asks for, but at least these, stands if it agrees with the
  // motion: inside the circle and turned at most max_rotation_deg from the
  // camera's predicted pose.
  int weak_min_inliers = 6;
  double max_rotation_deg = 10;
};

struct PositionPrior {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius_m = 0;
  bool constant_velocity = false;  // from two fixes; else the last fix alone
  std::string last_fix;            // the query it extrapolates from
};

// Whether a pose from `inliers` correspondences stands beside the prior
// (`predicted`: the camera's motion pose, if any). Twice the localizer's
// `min_inliers` outweigh the prior (it may be the prior that is wrong) if
// the pose is `near_reference` — a reference camera within radius_m of it:
// a camera far outside the mapped area sees every point in one small blob,
// where a degenerate pose collects many inliers. `min_inliers` stand
// inside the circle; weak_min_inliers only inside it and turned like the
// predicted pose.
bool PoseAgreesWithPrior(const PositionPrior& prior, const std::optional<Pose>& predicted, const Pose& pose,
                         int inliers, int min_inliers, bool near_reference, const SequencePriorOptions& options);

class SequencePrior {
 public:
  explicit SequencePrior(const SequencePriorOptions& options = {}) : options_(options) {}

  // A localized query: `camera` groups the fixes of one camera of the rig
  // (their centres differ by the rig's baseline, so velocities are taken
  // within one camera when it has two fixes). Times need not be increasing,
  // but a prediction uses only fixes not later than its time.
  void AddFix(const std::string& name, const std::string& camera, double time_s, const Pose& pose);

  // Where a camera is at `time_s`; nullopt without a fix within max_gap_s.
  std::optional<PositionPrior> Predict(double time_s) const;

  // The pose of `camera` at `time_s`: its last fix's rotation at the
  // constant-velocity position. For a query that cannot be localized
  // itself (a blank frame); nullopt without a recent fix of that camera.
  std::optional<Pose> PredictPose(const std::string& camera, double time_s) const;

  const SequencePriorOptions& options() const { return options_; }

 private:
  struct Fix {
    std::string name, camera;
    double time_s;
    Pose pose;
  };
  // The fixes (indices [first, last)) from a little more than max_gap_s
  // before time_s to time_s.
  std::pair<std::size_t, std::size_t> Window(double time_s) const;
  // The latest fix at or before time_s within max_gap_s that is `wanted`.
  const Fix* LatestWhere(double time_s, const std::function<bool(const Fix&)>& wanted) const;
  // The latest fix at or before time_s (of `camera` if not empty) within max_gap_s.
  const Fix* Latest(double time_s, const std::string& camera) const;
  // The velocity at `last`: from its camera's earlier fix, else from another
  // camera's latest two fixes, else from any earlier fix.
  std::optional<Eigen::Vector3d> Velocity(const Fix& last) const;

  SequencePriorOptions options_;
  std::vector<Fix> fixes_;  // by time
};

}  // namespace proca
