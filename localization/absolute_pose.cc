#include "localization/absolute_pose.h"

#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <memory>

#include <opengv/absolute_pose/CentralAbsoluteAdapter.hpp>
#include <opengv/sac/Ransac.hpp>
#include <opengv/sac_problems/absolute_pose/AbsolutePoseSacProblem.hpp>

namespace proca {
namespace {

using SacProblem = opengv::sac_problems::absolute_pose::AbsolutePoseSacProblem;

double SecondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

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

AbsolutePoseResult Failure(std::string why) {
  AbsolutePoseResult r;
  r.failure = std::move(why);
  return r;
}

}  // namespace

AbsolutePoseResult EstimateAbsolutePose(const Camera& camera, const std::vector<Correspondence2d3d>& corr,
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
    return Failure("fewer than 4 usable correspondences (" + std::to_string(bearings.size()) + ")");
  }
  Pose pose;
  try {
    opengv::absolute_pose::CentralAbsoluteAdapter adapter(bearings, points);
    auto problem = std::make_shared<SacProblem>(adapter, SacProblem::KNEIP);
    // OpenGV seeds from the clock; reseed for reproducible runs. The
    // generator is bound by value, so bind again after seeding.
    problem->rng_alg_.seed(static_cast<std::mt19937::result_type>(options.seed));
    problem->rng_gen_ = std::make_shared<std::function<int()>>(std::bind(*problem->rng_dist_, problem->rng_alg_));
    opengv::sac::Ransac<SacProblem> ransac;
    ransac.sac_model_ = problem;
    const double focal = 0.5 * (camera.FocalX() + camera.FocalY());
    ransac.threshold_ = 1.0 - std::cos(std::atan(options.max_error_px / focal));
    ransac.max_iterations_ = options.max_iterations;
    ransac.probability_ = options.confidence;
    if (!ransac.computeModel() || !ransac.model_coefficients_.allFinite()) {
      AbsolutePoseResult r = Failure("RANSAC found no pose");
      r.ransac_seconds = SecondsSince(t0);
      return r;
    }
    pose = Pose::FromCameraToWorld(ransac.model_coefficients_);
  } catch (const std::exception& e) {
    return Failure(std::string("RANSAC failed: ") + e.what());
  }
  AbsolutePoseResult r;
  r.inliers = Inliers(camera, pose, corr, options.max_error_px, &r.mean_inlier_error_px);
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
    // The refined pose replaces the RANSAC pose unless it lost many inliers
    // (a wrong basin); a few borderline ones may come and go. Up to three
    // rounds, since the refined pose may gain inliers the RANSAC pose missed.
    for (int round = 0; round < 3; ++round) {
      const std::optional<Pose> refined = RefinePose(camera, corr, r.inliers, r.pose, options.refinement);
      if (!refined) break;
      double mean = 0;
      std::vector<int> in = Inliers(camera, *refined, corr, options.max_error_px, &mean);
      if (static_cast<int>(in.size()) < options.min_inliers || 10 * in.size() < 9 * r.inliers.size()) break;
      const bool same = in == r.inliers;
      r.pose = *refined;
      r.inliers = std::move(in);
      r.mean_inlier_error_px = mean;
      if (same) break;
    }
    r.refine_seconds = SecondsSince(t1);
  }
  r.success = true;
  return r;
}

}  // namespace proca
