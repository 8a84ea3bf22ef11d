#include "localization/absolute_pose.h"

#include <chrono>
#include <cmath>
#include <memory>

#include <opengv/absolute_pose/CentralAbsoluteAdapter.hpp>
#include <opengv/sac_problems/absolute_pose/AbsolutePoseSacProblem.hpp>

#include "localization/pose_solver_steps.h"

namespace proca {
namespace {

using SacProblem = opengv::sac_problems::absolute_pose::AbsolutePoseSacProblem;

// Inliers of a pose: in front of the camera and within the pixel threshold.
std::vector<int> Inliers(const Camera& camera, const Pose& pose, const std::vector<Correspondence2d3d>& corr,
                         double max_error_px, double* mean_error) {
  std::vector<int> in;
  double sum = 0;
  for (std::size_t i = 0; i < corr.size(); ++i) {
    const std::optional<double> e = ReprojectionErrorPx(camera, pose, corr[i]);
    if (e && *e <= max_error_px) {
      in.push_back(static_cast<int>(i));
      sum += *e;
    }
  }
  if (mean_error != nullptr) *mean_error = in.empty() ? 0 : sum / static_cast<double>(in.size());
  return in;
}

// One RANSAC, refinement and count at options.max_error_px.
AbsolutePoseResult EstimateAtThreshold(const Camera& camera, const std::vector<Correspondence2d3d>& corr,
                                       const AbsolutePoseOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  opengv::bearingVectors_t bearings;
  opengv::points_t points;
  for (const Correspondence2d3d& c : corr) {
    const std::optional<Eigen::Vector3d> b = camera.Unproject(c.pixel);
    if (!b || !c.point.allFinite()) continue;
    bearings.push_back(*b);
    points.push_back(c.point);
  }
  if (bearings.size() < 4) {
    return PoseFailure("fewer than 4 usable correspondences (" + std::to_string(bearings.size()) + ")");
  }
  const auto ransac = [&]() {
    opengv::absolute_pose::CentralAbsoluteAdapter adapter(bearings, points);
    const auto problem = std::make_shared<SacProblem>(adapter, SacProblem::KNEIP);
    return RunSeededRansac(problem, 0.5 * (camera.FocalX() + camera.FocalY()), options);
  };
  return RansacRefineAndCount(
      ransac, [&](const Pose& p, double* mean) { return Inliers(camera, p, corr, options.max_error_px, mean); },
      [&](const std::vector<int>& use, const Pose& from) {
        return RefinePose(camera, corr, use, from, options.refinement);
      },
      options, t0, "pose");
}

}  // namespace

AbsolutePoseResult EstimateAbsolutePose(const Camera& camera, const std::vector<Correspondence2d3d>& corr,
                                        const AbsolutePoseOptions& options) {
  if (options.tight_error_px <= 0 || options.tight_error_px >= options.max_error_px) {
    return EstimateAtThreshold(camera, corr, options);
  }
  AbsolutePoseOptions tight = options;
  tight.max_error_px = options.tight_error_px;
  AbsolutePoseResult first = EstimateAtThreshold(camera, corr, tight);
  AbsolutePoseResult second = EstimateAtThreshold(camera, corr, options);
  const double ransac_s = first.ransac_seconds + second.ransac_seconds;
  const double refine_s = first.refine_seconds + second.refine_seconds;
  // Both placed it: the pose that explains more correspondences within the
  // tight threshold (a tight RANSAC that missed the true pose may still
  // find a few chance inliers; ties to the tight pass).
  bool tight_wins = first.success;
  if (first.success && second.success) {
    tight_wins = Inliers(camera, second.pose, corr, options.tight_error_px, nullptr).size() <= first.inliers.size();
  }
  AbsolutePoseResult r = tight_wins ? std::move(first) : std::move(second);
  r.ransac_seconds = ransac_s;
  r.refine_seconds = refine_s;
  return r;
}

}  // namespace proca
