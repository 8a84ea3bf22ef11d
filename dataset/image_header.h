// The pixel size of a JPEG or PNG file from its header, and whether the
// file is whole, without decoding it: cheap enough to check every reference
// image against its camera before COLMAP runs.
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
// The smaller of width and height; 0 when ReadImageSize gives nullopt
// (what the PROCA place-input default takes as "unknown").
int ShorterImageSide(const std::filesystem::path& path);

// Both at once, from one read of the file (what `map` and `localize` check
// for every image).
struct ImageFileCheck {
  std::optional<ImageSize> size;  // as ReadImageSize
  bool complete = false;          // as ImageFileIsComplete
};
ImageFileCheck CheckImageFile(const std::filesystem::path& path);

// False for a JPEG without its end-of-image marker after the first scan, or
// a PNG without its IEND chunk: a file cut short, which decoders fill with
// grey and warn about instead of failing. (Entropy-coded JPEG data cannot
// hold the end marker, so trailers after it are allowed.)
bool ImageFileIsComplete(const std::filesystem::path& path);

}  // namespace proca
