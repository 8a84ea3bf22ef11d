// Pose-only refinement: Ceres minimises the robust reprojection error in
// pixels through the real camera model (distortion included), the 3D
// points fixed.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "geometry/camera.h"
#include "geometry/pose.h"

namespace proca {

struct Correspondence2d3d {
  Eigen::Vector2d pixel;  // COLMAP pixel convention
  Eigen::Vector3d point;  // world
};

enum class RobustLoss { kHuber, kCauchy };

struct PoseRefinementOptions {
  RobustLoss loss = RobustLoss::kCauchy;
  double loss_scale_px = 1.0;
  int max_iterations = 50;
};

// Refines `initial` on the correspondences listed in `use`. nullopt when
// Ceres reports an unusable solution or the result is not finite.
std::optional<Pose> RefinePose(const Camera& camera, const std::vector<Correspondence2d3d>& correspondences,
                               const std::vector<int>& use, const Pose& initial,
                               const PoseRefinementOptions& options = {});

// Reprojection error in pixels; nullopt for a point at or behind the camera.
std::optional<double> ReprojectionErrorPx(const Camera& camera, const Pose& pose, const Correspondence2d3d& c);

}  // namespace proca
