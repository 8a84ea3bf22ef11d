// The queries of a localization run: from a CMU-Seasons slice (test list,
// query/ images, camera from the name, ground truth where the slice has it)
// or from an hloc-style query list (`name MODEL W H params`) with an image
// folder and, optionally, a ground-truth pose file.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "geometry/camera.h"
#include "geometry/pose.h"

namespace proca {

struct QueryItem {
  std::string name;  // as listed
  std::filesystem::path image;
  std::string camera_key;  // CMU camera id (c0, c1) or the query name
  Camera camera;
  std::optional<Pose> truth;
  std::string condition;  // Table I column (Sunny, Snow, ...) or empty
};

std::vector<QueryItem> QueriesFromCmuSlice(const std::filesystem::path& dataset, int slice);
// `truth` (optional): poses in submission format (name qw qx qy qz tx ty tz).
std::vector<QueryItem> QueriesFromList(const std::filesystem::path& list, const std::filesystem::path& images,
                                       const std::filesystem::path& truth);

}  // namespace proca
