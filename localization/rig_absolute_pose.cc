#include "localization/rig_absolute_pose.h"

#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <memory>

#include <opengv/absolute_pose/NoncentralAbsoluteAdapter.hpp>
#include <opengv/sac/Ransac.hpp>
#include <opengv/sac_problems/absolute_pose/AbsolutePoseSacProblem.hpp>

#include "geometry/reprojection_cost.h"

namespace proca {
namespace {

using SacProblem = opengv::sac_problems::absolute_pose::AbsolutePoseSacProblem;

double SecondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

bool ValidCamera(const std::vector<RigCamera>& rig, int camera) {
  return camera >= 0 && static_cast<std::size_t>(camera) < rig.size();
}

// Inliers of a rig pose: in front of their camera and within the pixel threshold.
std::vector<int> Inliers(const std::vector<RigCamera>& rig, const Pose& rig_from_world,
                         const std::vector<RigCorrespondence>& corr, double max_error_px, double* mean_error) {
  std::vector<Pose> poses;
  for (std::size_t i = 0; i < rig.size(); ++i) poses.push_back(rig[i].cam_from_rig * rig_from_world);
  std::vector<int> in;
  double sum = 0;
  for (std::size_t i = 0; i < corr.size(); ++i) {
    if (!ValidCamera(rig, corr[i].camera)) continue;
    const std::optional<double> e =
        ReprojectionErrorPx(rig[corr[i].camera].camera, poses[corr[i].camera], corr[i].observation);
    if (e && *e <= max_error_px) {
      in.push_back(static_cast<int>(i));
      sum += *e;
    }
  }
  if (mean_error != nullptr) *mean_error = in.empty() ? 0 : sum / static_cast<double>(in.size());
  return in;
}

std::vector<int> PerCamera(const std::vector<RigCamera>& rig, const std::vector<RigCorrespondence>& corr,
                           const std::vector<int>& inliers) {
  std::vector<int> counts(rig.size(), 0);
  for (int i : inliers) ++counts[corr[i].camera];
  return counts;
}

RigPoseResult Failure(std::string why) {
  RigPoseResult r;
  r.failure = std::move(why);
  return r;
}

}  // namespace

std::optional<Pose> RefineRigPose(const std::vector<RigCamera>& rig, const std::vector<RigCorrespondence>& corr,
                                  const std::vector<int>& use, const Pose& initial,
                                  const PoseRefinementOptions& options) {
  const Eigen::Quaterniond& q0 = initial.Quaternion();
  double q[4] = {q0.w(), q0.x(), q0.y(), q0.z()};
  double t[3] = {initial.Translation().x(), initial.Translation().y(), initial.Translation().z()};
  ceres::Problem problem;
  problem.AddParameterBlock(q, 4, new ceres::QuaternionManifold());
  problem.AddParameterBlock(t, 3);
  int added = 0;
  for (int i : use) {
    const RigCorrespondence& c = corr.at(static_cast<std::size_t>(i));
    if (!ValidCamera(rig, c.camera)) continue;
    const RigCamera& cam = rig[c.camera];
    // Ceres must start from a valid evaluation: skip points behind their camera.
    if (!((cam.cam_from_rig * initial).Transform(c.observation.point).z() > 1e-9)) continue;
    ceres::LossFunction* loss = options.loss == RobustLoss::kHuber
                                    ? static_cast<ceres::LossFunction*>(new ceres::HuberLoss(options.loss_scale_px))
                                    : new ceres::CauchyLoss(options.loss_scale_px);
    const Eigen::Quaterniond& qc = cam.cam_from_rig.Quaternion();
    problem.AddResidualBlock(RigPoseReprojectionCost::Create(
                                 CameraIntrinsics::Of(cam.camera), c.observation.pixel, c.observation.point,
                                 Eigen::Vector4d(qc.w(), qc.x(), qc.y(), qc.z()), cam.cam_from_rig.Translation()),
                             loss, q, t);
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

RigPoseResult EstimateRigPose(const std::vector<RigCamera>& rig, const std::vector<RigCorrespondence>& corr,
                              const AbsolutePoseOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (rig.empty()) return Failure("a rig without cameras");
  // OpenGV's camera offsets are the cameras' centres in the rig frame, its
  // rotations camera -> rig.
  opengv::translations_t offsets;
  opengv::rotations_t rotations;
  double focal = 0;
  for (const RigCamera& c : rig) {
    const Pose rig_from_cam = c.cam_from_rig.Inverse();
    offsets.push_back(rig_from_cam.Translation());
    rotations.push_back(rig_from_cam.Rotation());
    focal += 0.5 * (c.camera.FocalX() + c.camera.FocalY()) / static_cast<double>(rig.size());
  }
  opengv::bearingVectors_t bearings;
  std::vector<int> cameras;
  opengv::points_t points;
  for (const RigCorrespondence& c : corr) {
    if (!ValidCamera(rig, c.camera)) continue;
    const std::optional<Eigen::Vector3d> b = rig[c.camera].camera.Unproject(c.observation.pixel);
    if (!b || !c.observation.point.allFinite()) continue;
    bearings.push_back(*b);
    cameras.push_back(c.camera);
    points.push_back(c.observation.point);
  }
  if (bearings.size() < 4) {
    return Failure("fewer than 4 usable correspondences (" + std::to_string(bearings.size()) + ")");
  }
  Pose pose;
  try {
    opengv::absolute_pose::NoncentralAbsoluteAdapter adapter(bearings, cameras, points, offsets, rotations);
    auto problem = std::make_shared<SacProblem>(adapter, SacProblem::GP3P);
    // Seeded as in EstimateAbsolutePose, for reproducible runs.
    problem->rng_alg_.seed(static_cast<std::mt19937::result_type>(options.seed));
    problem->rng_gen_ = std::make_shared<std::function<int()>>(std::bind(*problem->rng_dist_, problem->rng_alg_));
    opengv::sac::Ransac<SacProblem> ransac;
    ransac.sac_model_ = problem;
    ransac.threshold_ = 1.0 - std::cos(std::atan(options.max_error_px / focal));
    ransac.max_iterations_ = options.max_iterations;
    ransac.probability_ = options.confidence;
    if (!ransac.computeModel() || !ransac.model_coefficients_.allFinite()) {
      RigPoseResult r = Failure("RANSAC found no rig pose");
      r.ransac_seconds = SecondsSince(t0);
      return r;
    }
    // The model is rig -> world, as a camera's is camera -> world.
    pose = Pose::FromCameraToWorld(ransac.model_coefficients_);
  } catch (const std::exception& e) {
    return Failure(std::string("RANSAC failed: ") + e.what());
  }
  RigPoseResult r;
  r.inliers = Inliers(rig, pose, corr, options.max_error_px, &r.mean_inlier_error_px);
  r.ransac_inliers = static_cast<int>(r.inliers.size());
  r.ransac_seconds = SecondsSince(t0);
  if (r.ransac_inliers < options.min_inliers) {
    r.failure =
        "too few inliers (" + std::to_string(r.ransac_inliers) + " < " + std::to_string(options.min_inliers) + ")";
    r.inliers.clear();
    r.inliers_per_camera.assign(rig.size(), 0);
    return r;
  }
  r.rig_from_world = pose;
  if (options.refine) {
    const auto t1 = std::chrono::steady_clock::now();
    // As for one camera: keep a refined pose unless it lost many inliers.
    for (int round = 0; round < 3; ++round) {
      const std::optional<Pose> refined = RefineRigPose(rig, corr, r.inliers, r.rig_from_world, options.refinement);
      if (!refined) break;
      double mean = 0;
      std::vector<int> in = Inliers(rig, *refined, corr, options.max_error_px, &mean);
      if (static_cast<int>(in.size()) < options.min_inliers || 10 * in.size() < 9 * r.inliers.size()) break;
      const bool same = in == r.inliers;
      r.rig_from_world = *refined;
      r.inliers = std::move(in);
      r.mean_inlier_error_px = mean;
      if (same) break;
    }
    r.refine_seconds = SecondsSince(t1);
  }
  r.inliers_per_camera = PerCamera(rig, corr, r.inliers);
  r.success = true;
  return r;
}

}  // namespace proca
