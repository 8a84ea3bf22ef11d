// A COLMAP 3.8 sparse model in memory, and its text and binary files
// (cameras, images, points3D). Ids are COLMAP's own: camera and image ids
// are 32-bit, point ids 64-bit. Byte layouts: docs/colmap.md.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geometry/camera.h"
#include "geometry/pose.h"

namespace proca {

// COLMAP's "no 3D point" marker for a keypoint (-1 in text files).
inline constexpr std::uint64_t kNoPoint3D = ~std::uint64_t{0};

struct ColmapImage {
  std::uint32_t id = 0;
  std::uint32_t camera_id = 0;
  std::string name;
  Pose pose;  // world-to-camera
  std::vector<Eigen::Vector2d> points2d;  // COLMAP pixel convention
  std::vector<std::uint64_t> point3d_ids;  // parallel to points2d; kNoPoint3D if none
};

struct ColmapTrackElement {
  std::uint32_t image_id = 0;
  std::uint32_t point2d_idx = 0;
  bool operator==(const ColmapTrackElement& other) const {
    return image_id == other.image_id && point2d_idx == other.point2d_idx;
  }
};

struct ColmapPoint3D {
  std::uint64_t id = 0;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  std::array<std::uint8_t, 3> rgb = {0, 0, 0};
  double error = 0;  // mean reprojection error, pixels
  std::vector<ColmapTrackElement> track;
};

struct ColmapModel {
  std::map<std::uint32_t, Camera> cameras;
  std::map<std::uint32_t, ColmapImage> images;
  std::map<std::uint64_t, ColmapPoint3D> points3d;
};

enum class ColmapModelFormat { kText, kBinary };

// Reads DIR/{cameras,images,points3D}.{txt|bin}; points3D may be absent or
// empty (a model of poses only, as `point_triangulator` takes). Prefers the
// binary files when both exist. Throws InputError naming the file (and line
// for text), for truncated or corrupt files, or when an image names a
// camera that is not in the model.
ColmapModel ReadColmapModel(const std::filesystem::path& dir);
ColmapModel ReadColmapModel(const std::filesystem::path& dir, ColmapModelFormat format);

// Writes the three files atomically; creates `dir` if needed. Image names
// must not contain whitespace (COLMAP's text parser splits on it).
void WriteColmapModel(const std::filesystem::path& dir, const ColmapModel& model,
                      ColmapModelFormat format);

}  // namespace proca
