#include "localization/pose_refinement.h"

#include "geometry/reprojection_cost.h"
#include "localization/pose_solver_steps.h"

namespace proca {

std::optional<double> ReprojectionErrorPx(const Camera& camera, const Pose& pose, const Correspondence2d3d& c) {
  const std::optional<Eigen::Vector2d> uv = camera.Project(pose.Transform(c.point));
  if (!uv) return std::nullopt;
  return (*uv - c.pixel).norm();
}

std::optional<Pose> RefinePose(const Camera& camera, const std::vector<Correspondence2d3d>& corr,
                               const std::vector<int>& use, const Pose& initial, const PoseRefinementOptions& options) {
  const CameraIntrinsics intrinsics = CameraIntrinsics::Of(camera);
  PoseProblem problem(initial);
  for (int i : use) {
    const Correspondence2d3d& c = corr.at(static_cast<std::size_t>(i));
    // Ceres must start from a valid evaluation: skip points behind the camera.
    if (!(initial.Transform(c.point).z() > 1e-9)) continue;
    problem.Add(PoseReprojectionCost::Create(intrinsics, c.pixel, c.point), options);
  }
  return problem.Solve(options);
}

}  // namespace proca
