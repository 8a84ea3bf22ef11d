// Query features: OpenCV SIFT turned into RootSIFT bytes exactly as COLMAP
// stores its descriptors (L1-normalise, square root, round(512 v) clamped to
// 255; docs/colmap.md), with keypoints in COLMAP's pixel convention (OpenCV's 0.25 px upsampling
// offset removed), so that
// query features match a COLMAP-built map. OpenCV stays in the .cc.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <Eigen/Core>

namespace proca {

inline constexpr int kDescriptorSize = 128;

struct SiftOptions {
  int max_features = 2048;          // the strongest are kept
  double contrast_threshold = 0.02;  // about COLMAP's feature count (OpenCV's default 0.04 gives a third)
  double edge_threshold = 10;
};

struct ImageFeatures {
  int width = 0, height = 0;
  std::vector<Eigen::Vector2f> keypoints;  // COLMAP convention: top-left pixel centre at (0.5, 0.5)
  std::vector<std::uint8_t> descriptors;   // keypoints.size() x 128 RootSIFT bytes
  std::size_t size() const { return keypoints.size(); }
};

// Throws InputError naming the file if it cannot be read as an image.
ImageFeatures ExtractSiftFeatures(const std::filesystem::path& image, const SiftOptions& options = {});
// From an 8-bit grayscale buffer (row-major, width x height).
ImageFeatures ExtractSiftFeatures(const std::uint8_t* gray, int width, int height,
                                  const SiftOptions& options = {});

// One SIFT descriptor (128 floats) to COLMAP's RootSIFT bytes.
void SiftToRootSiftBytes(const float* sift, std::uint8_t* out);

}  // namespace proca
