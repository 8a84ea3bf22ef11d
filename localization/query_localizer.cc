#include "localization/query_localizer.h"

#include <algorithm>
#include <chrono>
#include <unordered_map>
#include <utility>

#include "core/parallel_for.h"

namespace proca {

std::string_view LocalizationStatusName(LocalizationStatus s) {
  switch (s) {
    case LocalizationStatus::kRefined:
      return "refined";
    case LocalizationStatus::kFallback:
      return "fallback";
    case LocalizationStatus::kFailed:
      return "failed";
  }
  return "failed";
}

LocalizationResult LocalizeQuery(const Camera& camera, const ImageFeatures& query,
                                 const std::vector<CandidateFeatures>& candidates, const std::optional<Pose>& fallback,
                                 const LocalizerOptions& options) {
  LocalizationResult r;
  const auto t0 = std::chrono::steady_clock::now();
  // Match every candidate on its own (ratio and mutual checks are per image).
  std::vector<std::vector<DescriptorMatch>> matches(candidates.size());
  ParallelFor(candidates.size(), options.threads, [&](std::size_t c) {
    const CandidateFeatures& cf = candidates[c];
    matches[c] =
        MatchDescriptors(query.descriptors.data(), query.size(), cf.descriptors.data(), cf.size(), options.matching);
  });
  // Pool: one correspondence per (query keypoint, 3D point); a keypoint may
  // support several 3D points, as in hloc.
  // Per correspondence, the candidates (indices) whose matches gave it.
  std::vector<std::vector<std::size_t>> sources;
  std::vector<Correspondence2d3d> corr;
  std::unordered_map<std::uint64_t, std::size_t> seen;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    for (const DescriptorMatch& m : matches[c]) {
      const std::int64_t pid = candidates[c].point_ids[static_cast<std::size_t>(m.reference)];
      // Exact key: query indices stay below 2^21 features, point ids below 2^42.
      const std::uint64_t key = (static_cast<std::uint64_t>(pid) << 21) | static_cast<std::uint64_t>(m.query);
      const auto [it, inserted] = seen.emplace(key, sources.size());
      if (inserted) {
        sources.push_back({c});
        const Eigen::Vector2f& kp = query.keypoints[static_cast<std::size_t>(m.query)];
        corr.push_back({kp.cast<double>(), candidates[c].points[static_cast<std::size_t>(m.reference)]});
      } else {
        sources[it->second].push_back(c);
      }
    }
  }
  r.correspondences = static_cast<int>(corr.size());
  r.matching_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const AbsolutePoseResult p = EstimateAbsolutePose(camera, corr, options.pose);
  r.ransac_seconds = p.ransac_seconds;
  r.refine_seconds = p.refine_seconds;
  if (p.success) {
    r.status = LocalizationStatus::kRefined;
    r.pose = p.pose;
    r.inliers = static_cast<int>(p.inliers.size());
    r.inlier_ratio = corr.empty() ? 0 : static_cast<double>(r.inliers) / static_cast<double>(corr.size());
    r.covariance = EstimatePoseCovariance(camera, corr, p.inliers, p.pose, options.pose.refinement);
    r.matches = std::move(corr);
    r.mean_inlier_error_px = p.mean_inlier_error_px;
    std::vector<char> contributed(candidates.size(), 0);
    for (int i : p.inliers) {
      for (std::size_t c : sources[static_cast<std::size_t>(i)]) contributed[c] = 1;
    }
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      if (contributed[c]) r.contributing.push_back(candidates[c].image);
    }
    return r;
  }
  r.message = p.failure;
  r.matches = std::move(corr);
  if (fallback) {
    r.status = LocalizationStatus::kFallback;
    r.pose = *fallback;
  }
  return r;
}

}  // namespace proca
