// The map store: everything localization needs from a reference map in one
// versioned, checksummed binary file that loads in one read. Per reference
// image its camera, pose, keypoints (COLMAP pixel convention), RootSIFT
// descriptors (uint8, as COLMAP stores them) and the 3D point of each
// keypoint; per 3D point its position, colour, track and error.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geometry/camera.h"
#include "geometry/geodetic.h"
#include "geometry/pose.h"

namespace proca {

inline constexpr std::int32_t kNoMapPoint = -1;

struct MapCamera {
  std::string key;  // e.g. "c0"
  Camera camera;
};

struct MapImage {
  std::string name;
  std::uint32_t camera = 0;  // index into ReferenceMap::cameras
  Pose pose;                 // world to camera
  std::vector<Eigen::Vector2f> keypoints;
  std::vector<std::uint8_t> descriptors;  // keypoints.size() x 128
  std::vector<std::int32_t> point_of_keypoint;  // index into points, or kNoMapPoint
};

struct MapTrackElement {
  std::uint32_t image = 0;     // index into ReferenceMap::images
  std::uint32_t keypoint = 0;
};

struct MapPoint {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  std::array<std::uint8_t, 3> rgb = {0, 0, 0};
  float error = 0;  // COLMAP's mean reprojection error, pixels
  std::vector<MapTrackElement> track;
};

struct ReferenceMap {
  std::vector<MapCamera> cameras;
  std::vector<MapImage> images;
  std::vector<MapPoint> points;
  std::optional<GeodeticPoint> enu_origin;  // set for geo-tagged maps

  // A map folder as `proca map` writes it, or its store file (map.proca).
  // Throws InputError as LoadReferenceMap does.
  static ReferenceMap Load(const std::filesystem::path& map_dir_or_store);
};

// Written atomically. Throws InputError if the map is inconsistent.
void SaveReferenceMap(const std::filesystem::path& path, const ReferenceMap& map);
// Throws InputError for a missing, truncated, corrupted (checksum) or
// newer-version file.
ReferenceMap LoadReferenceMap(const std::filesystem::path& path);

// A short hex fingerprint of what a map is: its cameras, image names and
// poses, and point count. Indexes built for a map record it, so that one
// built for another map is refused.
std::string MapFingerprint(const ReferenceMap& map);

struct MapStats {
  std::size_t images = 0, points = 0, observations = 0;
  double mean_track_length = 0;
  double mean_reprojection_error_px = 0;  // recomputed through the camera models
  double observations_per_image = 0;
  // Reference images that see no 3D point (kept; they cannot be localized
  // against, but retrieval may still return them).
  std::vector<std::string> images_without_points;
};
MapStats ComputeMapStats(const ReferenceMap& map);

}  // namespace proca
