// Candidate reference images for the fine localization stage, from the map
// store: their features reduced to keypoints with a 3D point, and the
// oracle that picks candidates from a query's true pose (to tell retrieval
// failures from geometry failures).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "geometry/pose.h"
#include "localization/query_localizer.h"
#include "mapping/map_store.h"

namespace proca {

// Throws InputError for an image index that is not in the map.
CandidateFeatures CandidateFeaturesOf(const ReferenceMap& map, std::uint32_t image);

struct OracleOptions {
  int k = 10;
  // Only reference images whose viewing direction is within this angle of
  // the query's: a camera looking the other way sees nothing in common.
  double max_view_angle_deg = 60;
  std::optional<std::uint32_t> camera;  // only images of this map camera (same physical camera)
};

// The k reference images nearest to the true camera centre, nearest first.
std::vector<std::uint32_t> OracleCandidates(const ReferenceMap& map, const Pose& truth, const OracleOptions& options);

}  // namespace proca
