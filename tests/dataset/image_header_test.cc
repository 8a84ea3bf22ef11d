#include "dataset/image_header.h"

#include <fstream>
#include <vector>

#include <gtest/gtest.h>

#include "dataset/synth/image_files.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

namespace fs = std::filesystem;

TEST(ImageHeaderTest, ReadsJpegAndPngSizesAsWritten) {
  testing::TempDir dir;
  const std::vector<std::uint8_t> rgb(37 * 23 * 3, 128);
  synth::WriteRgbImage(dir / "a.jpg", 37, 23, rgb);
  synth::WriteRgbImage(dir / "a.png", 37, 23, rgb);
  for (const char* name : {"a.jpg", "a.png"}) {
    const std::optional<ImageSize> s = ReadImageSize(dir / name);
    ASSERT_TRUE(s.has_value()) << name;
    EXPECT_EQ(s->width, 37) << name;
    EXPECT_EQ(s->height, 23) << name;
  }
}

TEST(ImageHeaderTest, RefusesMissingTruncatedAndForeignFiles) {
  testing::TempDir dir;
  EXPECT_FALSE(ReadImageSize(dir / "missing.jpg"));
  EXPECT_FALSE(ReadImageSize(dir.Write("text.jpg", "not an image")));
  EXPECT_FALSE(ReadImageSize(dir.Write("empty.png", "")));
  // A JPEG cut inside its headers, before the frame header.
  const std::vector<std::uint8_t> rgb(16 * 16 * 3, 50);
  synth::WriteRgbImage(dir / "full.jpg", 16, 16, rgb);
  std::ifstream in(dir / "full.jpg", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_FALSE(ReadImageSize(dir.Write("cut.jpg", bytes.substr(0, 20))));
  EXPECT_FALSE(ReadImageSize(dir.Write("cut.png", "\x89PNG\r\n\x1a\n")));
}

// Half a JPEG still has a readable header (and decoders fill the rest with
// grey): only the missing end marker tells.
TEST(ImageHeaderTest, FilesCutShortAreIncomplete) {
  testing::TempDir dir;
  std::vector<std::uint8_t> rgb(64 * 48 * 3);
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<std::uint8_t>((i * 7919) % 251);
  for (const char* name : {"a.jpg", "a.png"}) {
    SCOPED_TRACE(name);
    synth::WriteRgbImage(dir / name, 64, 48, rgb);
    EXPECT_TRUE(ImageFileIsComplete(dir / name));
    std::ifstream in(dir / name, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const fs::path half = dir.Write(std::string("half-") + name, bytes.substr(0, bytes.size() / 2));
    EXPECT_TRUE(ReadImageSize(half));
    EXPECT_FALSE(ImageFileIsComplete(half));
    // Bytes after the end (camera trailers) are allowed for JPEG.
    if (std::string(name) == "a.jpg") {
      EXPECT_TRUE(ImageFileIsComplete(dir.Write("trailer.jpg", bytes + "TRAILER")));
    }
  }
  EXPECT_FALSE(ImageFileIsComplete(dir / "missing.jpg"));
  EXPECT_FALSE(ImageFileIsComplete(dir.Write("text.jpg", "not an image at all")));
}

}  // namespace
}  // namespace proca
