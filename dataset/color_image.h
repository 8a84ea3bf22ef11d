// An 8-bit RGB image in memory (a camera's frame, a numpy array from
// Python), read from a file the way every reader of this project reads one
// (OpenCV's decoder; OpenCV stays in the .cc).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace proca {

struct ColorImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, R G B per pixel, width x height x 3
};

// Throws InputError naming the file if it cannot be read as an image.
ColorImage ReadColorImage(const std::filesystem::path& path);

// The image's luminance (ITU-R BT.601 weights, OpenCV's RGB to grey),
// row-major, width x height. A JPEG file read as grey is decoded to its Y
// channel directly, which can differ from this by a grey level.
std::vector<std::uint8_t> GrayPixels(const ColorImage& image);

// Throws InputError (prefixed by `what`, e.g. the query's name) unless the
// image has a positive size and exactly width x height x 3 bytes.
void CheckColorImage(const ColorImage& image, const std::string& what);

}  // namespace proca
