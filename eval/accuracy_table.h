// Benchmark accuracy grouped by a label (condition, area, foliage), one row
// per group and a final "All" row, as the paper's tables print them.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "geometry/pose_error.h"

namespace proca {

struct GroupedOutcome {
  std::string group;
  std::optional<PoseError> error;  // nullopt: no pose, a failure at every threshold
};

struct AccuracyRow {
  std::string group;
  Accuracy accuracy;
  double median_position_m = 0, median_rotation_deg = 0;  // over queries with a pose
};

// Groups in the order given, then any others in first-seen order; groups
// with no queries are left out; "All" last.
std::vector<AccuracyRow> AccuracyByGroup(const std::vector<GroupedOutcome>& outcomes,
                                         const std::vector<std::string>& order = {});

}  // namespace proca
