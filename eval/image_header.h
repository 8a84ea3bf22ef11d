// The pixel size of a JPEG or PNG file from its header, without decoding
// it: cheap enough to check every reference image against its camera
// before COLMAP runs.
#pragma once

#include <filesystem>
#include <optional>

namespace proca {

struct ImageSize {
  int width = 0, height = 0;
};

// nullopt for a file that is missing, not JPEG or PNG, or whose header is
// truncated or corrupt.
std::optional<ImageSize> ReadImageSize(const std::filesystem::path& path);

}  // namespace proca
