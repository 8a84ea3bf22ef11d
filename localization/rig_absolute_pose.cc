#include "localization/rig_absolute_pose.h"

#include <chrono>
#include <cmath>
#include <memory>

#include <opengv/absolute_pose/NoncentralAbsoluteAdapter.hpp>
#include <opengv/sac_problems/absolute_pose/AbsolutePoseSacProblem.hpp>

#include "geometry/reprojection_cost.h"
#include "localization/pose_solver_steps.h"

namespace proca {
namespace {

using SacProblem = opengv::sac_problems::absolute_pose::AbsolutePoseSacProblem;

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
  PoseProblem problem(initial);
  for (int i : use) {
    const RigCorrespondence& c = corr.at(static_cast<std::size_t>(i));
    if (!ValidCamera(rig, c.camera)) continue;
    const RigCamera& cam = rig[c.camera];
    // Ceres must start from a valid evaluation: skip points behind their camera.
    if (!((cam.cam_from_rig * initial).Transform(c.observation.point).z() > 1e-9)) continue;
    const Eigen::Quaterniond& qc = cam.cam_from_rig.Quaternion();
    problem.Add(RigPoseReprojectionCost::Create(CameraIntrinsics::Of(cam.camera), c.observation.pixel,
                                                c.observation.point, Eigen::Vector4d(qc.w(), qc.x(), qc.y(), qc.z()),
                                                cam.cam_from_rig.Translation()),
                options);
  }
  return problem.Solve(options);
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
  // OpenGV's model is rig -> world, as a camera's is camera -> world.
  const auto ransac = [&]() {
    opengv::absolute_pose::NoncentralAbsoluteAdapter adapter(bearings, cameras, points, offsets, rotations);
    const auto problem = std::make_shared<SacProblem>(adapter, SacProblem::GP3P);
    return RunSeededRansac(problem, focal, options);
  };
  RigPoseResult r;
  static_cast<AbsolutePoseResult&>(r) = RansacRefineAndCount(
      ransac, [&](const Pose& p, double* mean) { return Inliers(rig, p, corr, options.max_error_px, mean); },
      [&](const std::vector<int>& use, const Pose& from) {
        return RefineRigPose(rig, corr, use, from, options.refinement);
      },
      options, t0, "rig pose");
  r.inliers_per_camera = PerCamera(rig, corr, r.inliers);
  return r;
}

}  // namespace proca
