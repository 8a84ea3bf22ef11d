// Builds a reference map from images with known poses: COLMAP 3.8 run as
// subprocesses (features, sequential and spatial matching, triangulation
// with the poses fixed), then the map store. Every step leaves a marker in
// MAP/logs/, so a re-run resumes at the first unfinished step.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mapping/gps_adjustment.h"
#include "mapping/map_input.h"
#include "mapping/map_store.h"

namespace proca {

struct MapBuildOptions {
  std::filesystem::path out;
  int sequential_overlap = 10;
  int spatial_neighbors = 20;
  double spatial_max_distance_m = 25;
  double alignment_max_error_m = 10;  // GPS maps: RANSAC threshold of model_aligner
  // GPS maps: bundle-adjust the aligned models with the GPS positions as
  // priors (gps_adjustment.h); off keeps model_aligner's result.
  bool gps_adjustment = true;
  // The adjustment's settings (GPS sigma, smooth-path prior, ...). BuildMap
  // fills in what it derives itself: the rig's frames (`rig`), its
  // calibration (`rig_from`), the two-view geometries (`vehicle_start`) and
  // the threads.
  GpsAdjustmentOptions adjustment;
  // Maps from known poses: the geodetic point their world frame's origin is
  // at, as an ENU frame (x east, y north, z up), recorded in the store so
  // that localized poses can be placed on the globe. GPS maps take theirs
  // from the GPS.
  std::optional<GeodeticPoint> enu_origin;
  // GPS maps whose image names are CMU-Seasons' (img_<index>_c<k>_<ts>us):
  // tie the images of one index and timestamp into a rigid rig in the
  // adjustment. Off by default: it helps some slices and hurts others (README).
  bool rig = false;
  // With rig: a map whose two cameras came out sound (same vehicle, CMU
  // names), to take the rig's relative poses from and hold them fixed.
  std::filesystem::path rig_from;
  // Also adjust from the start that ignores the mapper's poses (rotations
  // from the database's two-view geometries and the GPS heading); the start
  // ending nearest the GPS positions is kept (gps_adjustment.h).
  bool vehicle_start = true;
  // Both set: the map is the given COLMAP model (binary or text) and its
  // database as they are — a CMU-Seasons slice's own sparse/ and
  // database<N>.db, their SIFT features and points — with no COLMAP step.
  // The input's images must include every image of the model (by file name).
  std::filesystem::path provided_model, provided_database;
  int threads = 2;
  // GPS maps: threads of COLMAP's incremental mapper (0: `threads`). One
  // thread makes its bundle adjustments, and so the model, repeatable.
  int mapper_threads = 0;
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
  // GPS maps: distances from the aligned camera centres to the GPS positions.
  double gps_median_m = 0, gps_max_m = 0;
  // GPS maps: the adjustment's one-line account (logs/gps_adjustment.log):
  // the starts adjusted, where each ended, which was kept.
  std::string gps_adjustment;
  std::size_t registered_images = 0;
  double seconds = 0;
  bool complete = false;
};

// The path of the map store inside a map folder.
std::filesystem::path MapStorePath(const std::filesystem::path& map_dir);
// What a command's --map names: a map folder (its store) or the store itself.
std::filesystem::path MapStoreOf(const std::filesystem::path& map_dir_or_store);
// The folder the map's reference images were read from, as recorded by
// BuildMap. Throws InputError if the map folder does not record it.
std::filesystem::path MapImageDir(const std::filesystem::path& map_dir);

// `progress(step_index, step_count, step_name)` before each step.
MapBuildReport BuildMap(const MapInput& input, const MapBuildOptions& options,
                        const std::function<void(int, int, const std::string&)>& progress = {});

}  // namespace proca
