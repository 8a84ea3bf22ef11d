// Builds a reference map from images with known poses: COLMAP 3.8 run as
// subprocesses (features, sequential and spatial matching, triangulation
// with the poses fixed), then the map store. Every step leaves a marker in
// MAP/logs/, so a re-run resumes at the first unfinished step.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "geometry/camera.h"
#include "geometry/pose.h"
#include "mapping/map_store.h"

namespace proca {

struct MapInputImage {
  std::string name;    // relative to MapInput::image_dir
  std::string camera;  // key into MapInput::cameras
  Pose pose;           // world to camera
};

struct MapInput {
  std::filesystem::path image_dir;
  std::map<std::string, Camera> cameras;
  std::vector<MapInputImage> images;
};

// A CMU-Seasons slice: database/ images, their ground-truth poses, the
// camera from each name. Throws InputError for a missing or empty image,
// or for an image on disk with no pose (naming it).
MapInput MapInputFromCmuSlice(const std::filesystem::path& dataset, int slice);
// A generic traversal: images in `image_dir` with poses from a COLMAP text
// or binary model (cameras, images; points3D may be absent or empty).
MapInput MapInputFromColmapModel(const std::filesystem::path& image_dir, const std::filesystem::path& model);

struct MapBuildOptions {
  std::filesystem::path out;
  int sequential_overlap = 10;
  int spatial_neighbors = 20;
  double spatial_max_distance_m = 25;
  int threads = 2;
  std::string stop_after;  // for tests and debugging: a step name, or empty
};

struct MapBuildStep {
  std::string name;
  double seconds = 0;
  bool skipped = false;  // done by an earlier run
};

struct MapBuildReport {
  std::vector<MapBuildStep> steps;
  MapStats stats;
  double seconds = 0;
  bool complete = false;
};

// The path of the map store inside a map folder.
std::filesystem::path MapStorePath(const std::filesystem::path& map_dir);

// `progress(step_index, step_count, step_name)` before each step.
MapBuildReport BuildMap(const MapInput& input, const MapBuildOptions& options,
                        const std::function<void(int, int, const std::string&)>& progress = {});

}  // namespace proca
