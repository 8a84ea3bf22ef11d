#include "eval/image_header.h"

#include <array>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>

namespace proca {
namespace {

std::uint32_t BigEndian(const unsigned char* b, int n) {
  std::uint32_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | b[i];
  return v;
}

std::optional<ImageSize> PngSize(std::ifstream& in) {
  // Signature (8), IHDR length (4) and type (4), then width and height.
  std::array<unsigned char, 24> h{};
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(h.data()), h.size())) return std::nullopt;
  if (BigEndian(h.data() + 12, 4) != 0x49484452u) return std::nullopt;  // "IHDR"
  const std::uint32_t w = BigEndian(h.data() + 16, 4), ht = BigEndian(h.data() + 20, 4);
  if (w == 0 || ht == 0 || w > 1u << 30 || ht > 1u << 30) return std::nullopt;
  return ImageSize{static_cast<int>(w), static_cast<int>(ht)};
}

std::optional<ImageSize> JpegSize(std::ifstream& in) {
  in.seekg(2);
  unsigned char m[2];
  // Walk the marker segments up to the first start-of-frame.
  while (in.read(reinterpret_cast<char*>(m), 2)) {
    if (m[0] != 0xFF) return std::nullopt;
    const unsigned char marker = m[1];
    if (marker == 0xFF) {  // fill byte
      in.seekg(-1, std::ios::cur);
      continue;
    }
    if (marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) continue;  // no length
    if (marker == 0xD9 || marker == 0xDA) return std::nullopt;  // end or scan before any frame header
    unsigned char len[2];
    if (!in.read(reinterpret_cast<char*>(len), 2)) return std::nullopt;
    const std::uint32_t length = BigEndian(len, 2);
    if (length < 2) return std::nullopt;
    const bool frame = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (frame) {
      unsigned char f[5];  // precision, height, width
      if (length < 7 || !in.read(reinterpret_cast<char*>(f), 5)) return std::nullopt;
      const std::uint32_t h = BigEndian(f + 1, 2), w = BigEndian(f + 3, 2);
      if (w == 0 || h == 0) return std::nullopt;
      return ImageSize{static_cast<int>(w), static_cast<int>(h)};
    }
    in.seekg(length - 2, std::ios::cur);
  }
  return std::nullopt;
}

// Position just after the first start-of-scan marker segment's header,
// walking the segments before it; 0 when there is none.
std::size_t FirstScan(const std::string& bytes) {
  std::size_t i = 2;
  while (i + 4 <= bytes.size()) {
    if (static_cast<unsigned char>(bytes[i]) != 0xFF) return 0;
    const unsigned char marker = static_cast<unsigned char>(bytes[i + 1]);
    if (marker == 0xFF) {
      ++i;
      continue;
    }
    if (marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) {
      i += 2;
      continue;
    }
    const std::size_t length = BigEndian(reinterpret_cast<const unsigned char*>(bytes.data()) + i + 2, 2);
    if (length < 2) return 0;
    if (marker == 0xDA) return i + 2 + length;
    i += 2 + length;
  }
  return 0;
}

}  // namespace

bool ImageFileIsComplete(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < 8) return false;
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(bytes[i]); };
  if (byte(0) == 0xFF && byte(1) == 0xD8) {
    const std::size_t scan = FirstScan(bytes);
    return scan > 0 && scan < bytes.size() && bytes.find("\xFF\xD9", scan) != std::string::npos;
  }
  if (byte(0) == 0x89 && byte(1) == 'P') {
    return bytes.size() >= 12 && bytes.compare(bytes.size() - 8, 4, "IEND") == 0;
  }
  return false;
}

std::optional<ImageSize> ReadImageSize(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char magic[2];
  if (!in || !in.read(reinterpret_cast<char*>(magic), 2)) return std::nullopt;
  if (magic[0] == 0xFF && magic[1] == 0xD8) return JpegSize(in);
  if (magic[0] == 0x89 && magic[1] == 'P') return PngSize(in);
  return std::nullopt;
}

}  // namespace proca
