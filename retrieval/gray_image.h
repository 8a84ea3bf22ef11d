// An 8-bit grayscale image in memory, and reading one from a file (OpenCV
// stays in the .cc).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "dataset/color_image.h"

namespace proca {

struct GrayImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  // row-major, width x height
};

// Throws InputError naming the file if it cannot be read as an image.
// `max_side` > 0: shrunk (area filter) so that the longer side is at most that.
GrayImage ReadGrayImage(const std::filesystem::path& path, int max_side = 0);
// The image in memory as grey (GrayPixels), shrunk as ReadGrayImage shrinks.
GrayImage GrayImageOf(const ColorImage& image, int max_side = 0);

}  // namespace proca
