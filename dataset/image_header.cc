#include "dataset/image_header.h"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>

namespace proca {
namespace {

std::uint32_t BigEndian(const std::string& b, std::size_t at, int n) {
  std::uint32_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | static_cast<unsigned char>(b[at + i]);
  return v;
}

std::optional<ImageSize> PngSize(const std::string& b) {
  // Signature (8), IHDR length (4) and type (4), then width and height.
  if (b.size() < 24 || BigEndian(b, 12, 4) != 0x49484452u) return std::nullopt;  // "IHDR"
  const std::uint32_t w = BigEndian(b, 16, 4), h = BigEndian(b, 20, 4);
  if (w == 0 || h == 0 || w > 1u << 30 || h > 1u << 30) return std::nullopt;
  return ImageSize{static_cast<int>(w), static_cast<int>(h)};
}

// One walk over a JPEG's marker segments up to its first start of scan: the
// size from the first frame header before it, and where the scan's
// entropy-coded data begins (0: no scan header).
struct JpegHeader {
  std::optional<ImageSize> size;
  std::size_t scan_data = 0;
};

JpegHeader ParseJpegHeader(const std::string& b) {
  JpegHeader h;
  std::size_t i = 2;
  while (i + 2 <= b.size()) {
    if (static_cast<unsigned char>(b[i]) != 0xFF) return h;
    const unsigned char marker = static_cast<unsigned char>(b[i + 1]);
    if (marker == 0xFF) {  // fill byte
      ++i;
      continue;
    }
    if (marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) {  // no length
      i += 2;
      continue;
    }
    if (marker == 0xD9 || i + 4 > b.size()) return h;  // end of image, or cut inside the headers
    const std::uint32_t length = BigEndian(b, i + 2, 2);
    if (length < 2) return h;
    if (marker == 0xDA) {
      h.scan_data = i + 2 + length;
      return h;
    }
    const bool frame = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (frame && !h.size) {
      // Precision, height, width.
      if (length < 7 || i + 9 > b.size()) return h;
      const std::uint32_t height = BigEndian(b, i + 5, 2), width = BigEndian(b, i + 7, 2);
      if (width == 0 || height == 0) return h;
      h.size = ImageSize{static_cast<int>(width), static_cast<int>(height)};
    }
    i += 2 + length;
  }
  return h;
}

bool IsJpeg(const std::string& b) {
  return b.size() >= 2 && static_cast<unsigned char>(b[0]) == 0xFF && static_cast<unsigned char>(b[1]) == 0xD8;
}
bool IsPng(const std::string& b) { return b.size() >= 2 && static_cast<unsigned char>(b[0]) == 0x89 && b[1] == 'P'; }

}  // namespace

ImageFileCheck CheckImageFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ImageFileCheck c;
  if (IsJpeg(b)) {
    const JpegHeader h = ParseJpegHeader(b);
    c.size = h.size;
    c.complete = h.scan_data > 0 && h.scan_data < b.size() && b.find("\xFF\xD9", h.scan_data) != std::string::npos;
  } else if (IsPng(b)) {
    c.size = PngSize(b);
    c.complete = b.size() >= 12 && b.compare(b.size() - 8, 4, "IEND") == 0;
  }
  return c;
}

std::optional<ImageSize> ReadImageSize(const std::filesystem::path& path) { return CheckImageFile(path).size; }

int ShorterImageSide(const std::filesystem::path& path) {
  const std::optional<ImageSize> size = ReadImageSize(path);
  return size ? std::min(size->width, size->height) : 0;
}

bool ImageFileIsComplete(const std::filesystem::path& path) { return CheckImageFile(path).complete; }

}  // namespace proca
