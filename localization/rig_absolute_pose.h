// The pose of a camera rig — cameras fixed to one vehicle, each with a known
// pose relative to the rig — from the 2D-3D correspondences of all its
// cameras at once: OpenGV's GP3P (non-central) inside its RANSAC, then Ceres
// refinement of the rig pose with every camera's reprojection error and a
// recount. Where each camera alone sees too few points (a hedge on one side
// of the road), the rig together may see enough. Never throws for bad
// geometry and never returns a non-finite pose.
#pragma once

#include <string>
#include <vector>

#include "geometry/camera.h"
#include "geometry/pose.h"
#include "localization/absolute_pose.h"
#include "localization/pose_refinement.h"

namespace proca {

struct RigCamera {
  Camera camera;
  Pose cam_from_rig;  // x_cam = cam_from_rig * x_rig
};

struct RigCorrespondence {
  int camera = 0;  // index into the rig
  Correspondence2d3d observation;
};

// `pose` is the rig's, world to rig (x_rig = pose * x_world).
struct RigPoseResult : AbsolutePoseResult {
  std::vector<int> inliers_per_camera;  // counts, one per rig camera

  // Camera `i`'s own pose, world to camera.
  Pose CameraPose(const std::vector<RigCamera>& rig, int i) const { return rig.at(i).cam_from_rig * pose; }
};

// `options` as for one camera: the pixel threshold (converted to an angle
// with the rig's mean focal length), iterations, seed, and min_inliers
// counted over all cameras together.
RigPoseResult EstimateRigPose(const std::vector<RigCamera>& rig, const std::vector<RigCorrespondence>& correspondences,
                              const AbsolutePoseOptions& options = {});

// Refines the rig pose on the correspondences listed in `use`; nullopt when
// Ceres reports an unusable solution.
std::optional<Pose> RefineRigPose(const std::vector<RigCamera>& rig,
                                  const std::vector<RigCorrespondence>& correspondences, const std::vector<int>& use,
                                  const Pose& initial, const PoseRefinementOptions& options = {});

}  // namespace proca
