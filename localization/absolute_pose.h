// The absolute pose of a calibrated camera from 2D-3D correspondences:
// OpenGV's P3P (Kneip) inside its RANSAC on undistorted unit bearings, then
// Ceres refinement on the inliers and a recount (at a tight and a loose
// threshold, the better of the two poses kept). Never throws for bad
// geometry and never returns a non-finite pose: failures are reported.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "geometry/camera.h"
#include "geometry/pose.h"
#include "localization/pose_refinement.h"

namespace proca {

struct AbsolutePoseOptions {
  double max_error_px = 8.0;  // RANSAC inlier threshold, converted to 1 - cos(angle) for OpenGV
  // When smaller than max_error_px (0: off), RANSAC, refinement and the
  // count run at both thresholds, and of two poses the one with more
  // correspondences within this one wins. At 8 px alone poses 0.3-1 m
  // off won with 50-140 inliers on the synthetic suburban slice (likely a
  // sideways step traded for a small turn, which distant points hardly
  // tell apart); the tight count tells them from the true pose where the
  // matches are good, and the loose pass still places a query with few,
  // noisier matches, or one whose tight RANSAC missed the true pose.
  double tight_error_px = 4.0;
  int max_iterations = 5000;
  double confidence = 0.9999;
  int min_inliers = 12;       // fewer after refinement: failure
  std::uint64_t seed = 1;     // same seed, same input: same result
  bool refine = true;
  PoseRefinementOptions refinement;
};

struct AbsolutePoseResult {
  bool success = false;
  Pose pose;                 // world to camera (for a rig, world to rig); identity when !success
  std::vector<int> inliers;  // indices into the correspondences
  int ransac_inliers = 0;    // before refinement
  double mean_inlier_error_px = 0;
  std::string failure;       // why, when !success
  double ransac_seconds = 0, refine_seconds = 0;
};

AbsolutePoseResult EstimateAbsolutePose(const Camera& camera, const std::vector<Correspondence2d3d>& correspondences,
                                        const AbsolutePoseOptions& options = {});

}  // namespace proca
