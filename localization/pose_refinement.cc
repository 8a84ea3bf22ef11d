#include "localization/pose_refinement.h"

#include "geometry/reprojection_cost.h"

namespace proca {

std::optional<double> ReprojectionErrorPx(const Camera& camera, const Pose& pose, const Correspondence2d3d& c) {
  const std::optional<Eigen::Vector2d> uv = camera.Project(pose.Transform(c.point));
  if (!uv) return std::nullopt;
  return (*uv - c.pixel).norm();
}

std::optional<Pose> RefinePose(const Camera& camera, const std::vector<Correspondence2d3d>& corr,
                               const std::vector<int>& use, const Pose& initial, const PoseRefinementOptions& options) {
  const Eigen::Quaterniond& q0 = initial.Quaternion();
  double q[4] = {q0.w(), q0.x(), q0.y(), q0.z()};
  double t[3] = {initial.Translation().x(), initial.Translation().y(), initial.Translation().z()};
  const CameraIntrinsics intrinsics = CameraIntrinsics::Of(camera);
  ceres::Problem problem;
  problem.AddParameterBlock(q, 4, new ceres::QuaternionManifold());
  problem.AddParameterBlock(t, 3);
  int added = 0;
  for (int i : use) {
    const Correspondence2d3d& c = corr.at(static_cast<std::size_t>(i));
    // Ceres must start from a valid evaluation: skip points behind the camera.
    if (!(initial.Transform(c.point).z() > 1e-9)) continue;
    ceres::LossFunction* loss = options.loss == RobustLoss::kHuber
                                    ? static_cast<ceres::LossFunction*>(new ceres::HuberLoss(options.loss_scale_px))
                                    : new ceres::CauchyLoss(options.loss_scale_px);
    problem.AddResidualBlock(PoseReprojectionCost::Create(intrinsics, c.pixel, c.point), loss, q, t);
    ++added;
  }
  if (added < 3) return std::nullopt;
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.logging_type = ceres::SILENT;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) return std::nullopt;
  const Eigen::Quaterniond qr(q[0], q[1], q[2], q[3]);
  const Eigen::Vector3d tr(t[0], t[1], t[2]);
  if (!qr.coeffs().allFinite() || !tr.allFinite() || qr.norm() < 0.5) return std::nullopt;
  return Pose(qr, tr);
}

}  // namespace proca
