// The queries of a localization run: from a CMU-Seasons slice (test list,
// query/ images, camera from the name, ground truth where the slice has it)
// or from an hloc-style query list (`name MODEL W H params`) with an image
// folder and, optionally, a ground-truth pose file.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "proca/localizer.h"

namespace proca {

// A slice's test images: the camera from the name's camera id (c0, c1, also
// the camera key), the time from its microseconds, the ground truth and
// the condition (Table I's column: Sunny, Snow, ...) where the slice has them.
std::vector<Query> QueriesFromCmuSlice(const std::filesystem::path& dataset, int slice);
// An hloc-style list, `name MODEL W H params` per line, its images in
// `images`; the camera key is the name. `truth` (optional): poses in
// submission format (name qw qx qy qz tx ty tz).
std::vector<Query> QueriesFromList(const std::filesystem::path& list, const std::filesystem::path& images,
                                       const std::filesystem::path& truth);

}  // namespace proca
