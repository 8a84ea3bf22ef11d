// Image files of the synthetic benchmark, written atomically (OpenCV stays
// in the .cc).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace proca::synth {

// 8-bit RGB, row-major.
void WriteRgbImage(const std::filesystem::path& path, int width, int height,
                   const std::vector<std::uint8_t>& rgb, int jpeg_quality = 92);
void WriteGrayImage(const std::filesystem::path& path, int width, int height,
                    const std::vector<std::uint8_t>& gray);
// An 8-bit image laid out as OpenCV keeps it (BGR for 3 channels, grey for
// 1; rows `row_bytes` apart), encoded as `format` (".png", ".jpg": a user's
// file name need not say) with OpenCV's default settings and written whole
// (WriteFileAtomically).
void WriteEncodedImage(const std::filesystem::path& path, const std::string& format, int width, int height,
                       int channels, const std::uint8_t* pixels, std::size_t row_bytes);
// Share of non-zero pixels of a mask image; throws InputError if unreadable.
double ReadMaskShare(const std::filesystem::path& path);

struct Thumbnail {
  std::string label;
  std::filesystem::path image;  // read from disk ...
  std::vector<std::uint8_t> rgb;  // ... or given (width x height)
  int width = 0, height = 0;
  std::filesystem::path mask;   // optional: tinted red where occluded
};
// A grid of labelled thumbnails, `columns` wide, each cell_w x cell_h.
void WriteContactSheet(const std::filesystem::path& path, const std::vector<Thumbnail>& cells,
                       int columns, int cell_w, int cell_h, const std::string& title);

}  // namespace proca::synth
