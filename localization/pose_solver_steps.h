// The steps the one-camera and the rig absolute pose share: OpenGV's RANSAC
// seeded and thresholded in pixels, a pose-only Ceres problem, and the
// rounds of refinement and inlier recount. Private to localization/ (it
// includes OpenGV and Ceres): include only from .cc files.
#pragma once

#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <ceres/ceres.h>
#include <opengv/sac/Ransac.hpp>

#include "geometry/pose.h"
#include "localization/absolute_pose.h"
#include "localization/pose_refinement.h"

namespace proca {

// A pose-only problem over one world-to-camera (or world-to-rig) pose: the
// rotation on Ceres' quaternion manifold, the translation free.
class PoseProblem {
 public:
  explicit PoseProblem(const Pose& initial);
  double* q() { return q_; }
  double* t() { return t_; }
  // One residual block over (q, t) under the options' robust loss.
  void Add(ceres::CostFunction* cost, const PoseRefinementOptions& options);
  // nullopt with fewer than three residuals, an unusable solution or a
  // non-finite pose.
  std::optional<Pose> Solve(const PoseRefinementOptions& options);

 private:
  double q_[4];
  double t_[3];
  ceres::Problem problem_;
  int residuals_ = 0;
};

// OpenGV's RANSAC on `problem`, its threshold the pixel error at `focal_px`
// as 1 - cos(angle), seeded from options.seed (OpenGV seeds from the
// clock; the generator is bound by value, so it is bound again after
// seeding). The model (camera or rig to world) or nullopt.
template <typename SacProblem>
std::optional<Eigen::Matrix<double, 3, 4>> RunSeededRansac(const std::shared_ptr<SacProblem>& problem,
                                                           double focal_px, const AbsolutePoseOptions& options) {
  problem->rng_alg_.seed(static_cast<std::mt19937::result_type>(options.seed));
  problem->rng_gen_ = std::make_shared<std::function<int()>>(std::bind(*problem->rng_dist_, problem->rng_alg_));
  opengv::sac::Ransac<SacProblem> ransac;
  ransac.sac_model_ = problem;
  ransac.threshold_ = 1.0 - std::cos(std::atan(options.max_error_px / focal_px));
  ransac.max_iterations_ = options.max_iterations;
  ransac.probability_ = options.confidence;
  if (!ransac.computeModel() || !ransac.model_coefficients_.allFinite()) return std::nullopt;
  return ransac.model_coefficients_;
}

// Refines a pose on the listed inliers (nullopt: no usable solution).
using PoseRefiner = std::function<std::optional<Pose>(const std::vector<int>&, const Pose&)>;
// The inliers of a pose, and their mean reprojection error in pixels.
using InlierCounter = std::function<std::vector<int>(const Pose&, double*)>;

// What both solvers do once their correspondences are bearings: `ransac`
// (OpenGV; it may throw) gives the camera or rig to world model, whose
// inliers are counted; with options.refine, up to three rounds of
// refinement and recount follow, each kept unless it lost many inliers (a
// wrong basin; a few borderline ones may come and go), since a refined pose
// may gain inliers the RANSAC pose missed. Times are measured from `t0`;
// `what` names the pose in the failure ("pose", "rig pose").
AbsolutePoseResult RansacRefineAndCount(const std::function<std::optional<Eigen::Matrix<double, 3, 4>>()>& ransac,
                                        const InlierCounter& inliers_of, const PoseRefiner& refine,
                                        const AbsolutePoseOptions& options, std::chrono::steady_clock::time_point t0,
                                        const std::string& what);

// A result that failed before RANSAC, for `why`.
AbsolutePoseResult PoseFailure(std::string why);

}  // namespace proca
