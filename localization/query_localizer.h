// Coarse-to-fine's fine half: a query's features matched to the 3D points
// seen by its candidate reference images, the 2D-3D correspondences pooled
// over all candidates, then the absolute pose. Plain data in and out, so
// that any map can supply the candidates (localization/map_candidates.h does it
// for the map store).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "localization/absolute_pose.h"
#include "localization/descriptor_matching.h"
#include "localization/pose_covariance.h"
#include "localization/sift_features.h"

namespace proca {

// One candidate reference image, reduced to its keypoints that have a 3D point.
struct CandidateFeatures {
  std::uint32_t image = 0;                // the caller's id for the image
  std::vector<std::uint8_t> descriptors;  // n x 128 RootSIFT bytes
  std::vector<std::int64_t> point_ids;    // n: the 3D point of each descriptor
  std::vector<Eigen::Vector3d> points;    // n: its world position
  std::size_t size() const { return point_ids.size(); }
};

struct LocalizerOptions {
  MatchOptions matching;
  AbsolutePoseOptions pose;
  int threads = 2;  // candidates are matched in parallel
};

enum class LocalizationStatus {
  kRefined,   // a pose from the correspondences
  kFallback,  // no pose with enough inliers: the given fallback (top-1 candidate's pose)
  kFailed,    // neither
};
std::string_view LocalizationStatusName(LocalizationStatus status);

struct LocalizationResult {
  LocalizationStatus status = LocalizationStatus::kFailed;
  Pose pose;  // world to camera; identity when failed
  int correspondences = 0, inliers = 0;
  double inlier_ratio = 0;
  double mean_inlier_error_px = 0;
  std::vector<std::uint32_t> contributing;  // candidates with at least one inlier, in input order
  std::string message;                      // why there is no refined pose
  std::vector<Correspondence2d3d> matches;  // the pooled 2D-3D correspondences (for a rig solver)
  std::optional<PoseCovariance> covariance; // of a refined pose, from its inliers (pose_covariance.h)
  double matching_seconds = 0, ransac_seconds = 0, refine_seconds = 0;
};

// Never throws for bad geometry; candidates may be empty.
LocalizationResult LocalizeQuery(const Camera& camera, const ImageFeatures& query,
                                 const std::vector<CandidateFeatures>& candidates,
                                 const std::optional<Pose>& fallback, const LocalizerOptions& options = {});

}  // namespace proca
