#include "localization/pose_solver_steps.h"

#include <exception>
#include <utility>

#include "core/elapsed_time.h"

namespace proca {
namespace {

void RefineAndRecount(const PoseRefiner& refine, const InlierCounter& inliers_of, int min_inliers, Pose* pose,
                      std::vector<int>* inliers, double* mean_error_px) {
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

}  // namespace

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


AbsolutePoseResult PoseFailure(std::string why) {
  AbsolutePoseResult r;
  r.failure = std::move(why);
  return r;
}

AbsolutePoseResult RansacRefineAndCount(const std::function<std::optional<Eigen::Matrix<double, 3, 4>>()>& ransac,
                                        const InlierCounter& inliers_of, const PoseRefiner& refine,
                                        const AbsolutePoseOptions& options, std::chrono::steady_clock::time_point t0,
                                        const std::string& what) {
  Pose pose;
  try {
    const std::optional<Eigen::Matrix<double, 3, 4>> model = ransac();
    if (!model) {
      AbsolutePoseResult r = PoseFailure("RANSAC found no " + what);
      r.ransac_seconds = SecondsSince(t0);
      return r;
    }
    pose = Pose::FromCameraToWorld(*model);
  } catch (const std::exception& e) {
    return PoseFailure(std::string("RANSAC failed: ") + e.what());
  }
  AbsolutePoseResult r;
  r.inliers = inliers_of(pose, &r.mean_inlier_error_px);
  r.ransac_inliers = static_cast<int>(r.inliers.size());
  r.ransac_seconds = SecondsSince(t0);
  if (r.ransac_inliers < options.min_inliers) {
    r.failure =
        "too few inliers (" + std::to_string(r.ransac_inliers) + " < " + std::to_string(options.min_inliers) + ")";
    r.inliers.clear();
    return r;
  }
  r.pose = pose;
  if (options.refine) {
    const auto t1 = std::chrono::steady_clock::now();
    RefineAndRecount(refine, inliers_of, options.min_inliers, &r.pose, &r.inliers, &r.mean_inlier_error_px);
    r.refine_seconds = SecondsSince(t1);
  }
  r.success = true;
  return r;
}

}  // namespace proca
