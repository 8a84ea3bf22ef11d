// The COLMAP peer: what a COLMAP user does instead of proca to localize
// queries against a map — a vocabulary tree built from the map's own
// database, the queries' SIFT features, vocabulary-tree matching against the
// reference images, and `image_registrator` into the map's model with the
// intrinsics fixed. Every COLMAP step is the real binary; its logs go to
// WORK/logs/.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "dataset/pose_list_io.h"
#include "geometry/camera.h"

namespace proca {

struct ColmapQuery {
  std::string name;  // relative to the query image folder
  Camera camera;
};

struct ColmapRegistrationOptions {
  std::filesystem::path work;  // created; holds the database copy, the tree, the registered model
  int visual_words = 4096;     // of the tree built from the map's descriptors
  int vocabulary_images = -1;  // the tree's k-means sees this many reference images (-1: all)
  int retrieved_images = 20;   // reference images matched per query
  int threads = 2;
};

struct ColmapRegistrationResult {
  std::vector<NamedPose> poses;  // registered queries only, world to camera
  std::vector<std::pair<std::string, double>> step_seconds;
  double vocabulary_seconds = 0;  // building the tree: a per-map cost
  double query_seconds = 0;       // extraction, matching and registration of all queries
};

// `map_dir` is a map built by `proca map` from known poses (its COLMAP
// model in colmap/sparse, database in colmap/database.db). Throws
// InputError for a map without them, a query name that is also a
// reference name, or a failing COLMAP step (quoting its log).
ColmapRegistrationResult RegisterWithColmap(const std::filesystem::path& map_dir,
                                            const std::filesystem::path& query_images,
                                            const std::vector<ColmapQuery>& queries,
                                            const ColmapRegistrationOptions& options,
                                            const std::function<void(const std::string&)>& progress = {});

}  // namespace proca
