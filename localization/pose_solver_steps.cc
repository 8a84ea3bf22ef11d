#include "localization/pose_solver_steps.h"

namespace proca {

PoseProblem::PoseProblem(const Pose& initial) {
  const Eigen::Quaterniond& q0 = initial.Quaternion();
  q_[0] = q0.w();
  q_[1] = q0.x();
  q_[2] = q0.y();
  q_[3] = q0.z();
  for (int k = 0; k < 3; ++k) t_[k] = initial.Translation()[k];
  problem_.AddParameterBlock(q_, 4, new ceres::QuaternionManifold());
  problem_.AddParameterBlock(t_, 3);
}

void PoseProblem::Add(ceres::CostFunction* cost, const PoseRefinementOptions& options) {
  ceres::LossFunction* loss = options.loss == RobustLoss::kHuber
                                  ? static_cast<ceres::LossFunction*>(new ceres::HuberLoss(options.loss_scale_px))
                                  : new ceres::CauchyLoss(options.loss_scale_px);
  problem_.AddResidualBlock(cost, loss, q_, t_);
  ++residuals_;
}

std::optional<Pose> PoseProblem::Solve(const PoseRefinementOptions& options) {
  if (residuals_ < 3) return std::nullopt;
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.logging_type = ceres::SILENT;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem_, &summary);
  if (!summary.IsSolutionUsable()) return std::nullopt;
  const Eigen::Quaterniond qr(q_[0], q_[1], q_[2], q_[3]);
  const Eigen::Vector3d tr(t_[0], t_[1], t_[2]);
  if (!qr.coeffs().allFinite() || !tr.allFinite() || qr.norm() < 0.5) return std::nullopt;
  return Pose(qr, tr);
}

void RefineAndRecount(const std::function<std::optional<Pose>(const std::vector<int>&, const Pose&)>& refine,
                      const std::function<std::vector<int>(const Pose&, double*)>& inliers_of, int min_inliers,
                      Pose* pose, std::vector<int>* inliers, double* mean_error_px) {
  for (int round = 0; round < 3; ++round) {
    const std::optional<Pose> refined = refine(*inliers, *pose);
    if (!refined) break;
    double mean = 0;
    std::vector<int> in = inliers_of(*refined, &mean);
    if (static_cast<int>(in.size()) < min_inliers || 10 * in.size() < 9 * inliers->size()) break;
    const bool same = in == *inliers;
    *pose = *refined;
    *inliers = std::move(in);
    *mean_error_px = mean;
    if (same) break;
  }
}

}  // namespace proca
