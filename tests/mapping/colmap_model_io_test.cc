#include "mapping/colmap_model.h"

#include <cstdlib>
#include <fstream>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "support/error_of.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

ColmapModel RandomModel() {
  std::mt19937 rng(9);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> px(0, 1000);
  ColmapModel m;
  m.cameras.emplace(1, Camera(CameraModel::kOpenCV, 1024, 768,
                              {868.993378, 866.063001, 525.942323, 420.042529, -0.399431, 0.188924,
                               0.000153, 0.000571}));
  m.cameras.emplace(7, Camera(CameraModel::kSimpleRadial, 512, 384, {400.5, 256, 192, -0.01}));
  for (std::uint32_t id = 1; id <= 6; ++id) {
    ColmapImage im;
    im.id = id * 3;
    im.camera_id = id % 2 ? 1 : 7;
    im.name = "slice2/database/img_0000" + std::to_string(id) + "_c0_1301925321000000us.jpg";
    im.pose = Pose(Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)),
                   Eigen::Vector3d(g(rng), g(rng), g(rng)) * 20);
    const int n = id == 4 ? 0 : 25;  // one image without keypoints
    for (int k = 0; k < n; ++k) {
      im.points2d.emplace_back(px(rng), px(rng));
      im.point3d_ids.push_back(k % 3 == 0 ? kNoPoint3D : static_cast<std::uint64_t>(k));
    }
    m.images.emplace(im.id, im);
  }
  for (std::uint64_t id = 1; id < 25; ++id) {
    ColmapPoint3D p;
    p.id = id;
    p.xyz = Eigen::Vector3d(g(rng), g(rng), g(rng)) * 50;
    p.rgb = {static_cast<std::uint8_t>(id), 128, 255};
    p.error = 0.25 * id;
    for (std::uint32_t image = 3; image <= 9; image += 3) {
      p.track.push_back({image, static_cast<std::uint32_t>(id)});
    }
    m.points3d.emplace(id, p);
  }
  return m;
}

void ExpectSameModel(const ColmapModel& a, const ColmapModel& b) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (const auto& [id, cam] : a.cameras) EXPECT_EQ(b.cameras.at(id), cam);
  ASSERT_EQ(a.images.size(), b.images.size());
  for (const auto& [id, im] : a.images) {
    const ColmapImage& other = b.images.at(id);
    EXPECT_EQ(other.name, im.name);
    EXPECT_EQ(other.camera_id, im.camera_id);
    EXPECT_LT((other.pose.Matrix() - im.pose.Matrix()).norm(), 1e-12);
    ASSERT_EQ(other.points2d.size(), im.points2d.size());
    for (std::size_t k = 0; k < im.points2d.size(); ++k) {
      EXPECT_LT((other.points2d[k] - im.points2d[k]).norm(), 1e-6);
    }
    EXPECT_EQ(other.point3d_ids, im.point3d_ids);
  }
  ASSERT_EQ(a.points3d.size(), b.points3d.size());
  for (const auto& [id, p] : a.points3d) {
    const ColmapPoint3D& other = b.points3d.at(id);
    EXPECT_LT((other.xyz - p.xyz).norm(), 1e-9);
    EXPECT_EQ(other.rgb, p.rgb);
    EXPECT_NEAR(other.error, p.error, 1e-9);
    EXPECT_EQ(other.track, p.track);
  }
}

TEST(ColmapModelIoTest, TextRoundTrip) {
  testing::TempDir dir;
  const ColmapModel m = RandomModel();
  WriteColmapModel(dir / "txt", m, ColmapModelFormat::kText);
  ExpectSameModel(ReadColmapModel(dir / "txt"), m);
}

TEST(ColmapModelIoTest, BinaryRoundTrip) {
  testing::TempDir dir;
  const ColmapModel m = RandomModel();
  WriteColmapModel(dir / "bin", m, ColmapModelFormat::kBinary);
  ExpectSameModel(ReadColmapModel(dir / "bin"), m);
}

// The real COLMAP binary converts our files both ways and we read its output:
// this pins the byte layouts and the text syntax to COLMAP 3.8 itself.
TEST(ColmapModelIoTest, RealColmapReadsAndWritesTheSameModel) {
  testing::TempDir dir;
  const ColmapModel m = RandomModel();
  WriteColmapModel(dir / "ours-bin", m, ColmapModelFormat::kBinary);
  WriteColmapModel(dir / "ours-txt", m, ColmapModelFormat::kText);
  fs::create_directories(dir / "colmap-txt");
  fs::create_directories(dir / "colmap-bin");
  const auto convert = [&](const std::string& in, const std::string& out, const char* type) {
    const std::string cmd = "colmap model_converter --input_path '" + (dir / in).string() +
                            "' --output_path '" + (dir / out).string() + "' --output_type " +
                            type + " > '" + (dir / "colmap.log").string() + "' 2>&1";
    return std::system(cmd.c_str());
  };
  ASSERT_EQ(convert("ours-bin", "colmap-txt", "TXT"), 0)
      << "colmap model_converter failed or `colmap` is not installed "
         "(scripts/install-deps.sh installs it)";
  ASSERT_EQ(convert("ours-txt", "colmap-bin", "BIN"), 0);
  ExpectSameModel(ReadColmapModel(dir / "colmap-txt", ColmapModelFormat::kText), m);
  ExpectSameModel(ReadColmapModel(dir / "colmap-bin", ColmapModelFormat::kBinary), m);
}

TEST(ColmapModelIoTest, PoseOnlyModelWithEmptyPointsLines) {
  testing::TempDir dir;
  dir.Write("m/cameras.txt", "# c\n1 PINHOLE 640 480 500 500 320 240\n");
  dir.Write("m/images.txt",
            "# Image list with two lines of data per image:\n"
            "1 1 0 0 0 0 0 0 1 a.jpg\n"
            "\n"
            "2 1 0 0 0 1 0 0 1 b.jpg\n"
            "\n");
  const ColmapModel m = ReadColmapModel(dir / "m");
  ASSERT_EQ(m.images.size(), 2u);
  EXPECT_TRUE(m.images.at(2).points2d.empty());
  EXPECT_DOUBLE_EQ(m.images.at(2).pose.Translation().x(), 1.0);
  EXPECT_TRUE(m.points3d.empty());
}

TEST(ColmapModelIoTest, TextErrorsNameFileAndLine) {
  testing::TempDir dir;
  dir.Write("m/cameras.txt", "1 PINHOLE 640 480 500 500 320 240\n");
  // Each step rewrites one file of the model, the others as the steps before left them.
  const testing::FileCase steps[] = {
      {"images.txt", "1 1 0 0 0 0 0 0 1 a.jpg\n", "images.txt:1: image 1 has no POINTS2D"},
      {"images.txt", "1 1 0 0 0 0 0 0 1 a.jpg\n10 20\n", "images.txt:2: POINTS2D line"},
      {"images.txt", "1 1 0 0 0 0 0 0 2 a.jpg\n\n", "refers to missing camera 2"},
      {"images.txt", "1 1 0 0 0 0 0 0 1 a b.jpg\n\n", "images.txt:1: expected 10 fields"},
      {"cameras.txt", "1 OPENCV_FISHEYE 640 480 500 500 320 240 0 0 0 0\n", "cameras.txt:1: unknown camera model"},
  };
  for (const auto& step : steps) {
    dir.Write(std::string("m/") + step.file, step.content);
    EXPECT_THAT([&] { ReadColmapModel(dir / "m"); }, ::testing::ThrowsMessage<InputError>(HasSubstr(step.message)))
        << step.file << ": " << step.content;
  }
}

TEST(ColmapModelIoTest, TruncatedOrCorruptBinaryIsRefused) {
  testing::TempDir dir;
  WriteColmapModel(dir / "m", RandomModel(), ColmapModelFormat::kBinary);
  const fs::path images = dir / "m/images.bin";
  const auto size = fs::file_size(images);
  fs::resize_file(images, size - 5);
  EXPECT_THAT([&] { ReadColmapModel(dir / "m"); },
              ::testing::ThrowsMessage<InputError>(
                  ::testing::AllOf(HasSubstr("images.bin: "), HasSubstr("truncated"))));
  // A huge count in the header must not be trusted.
  {
    std::fstream f(images, std::ios::in | std::ios::out | std::ios::binary);
    const std::uint64_t n = 1ull << 40;
    f.write(reinterpret_cast<const char*>(&n), sizeof(n));
  }
  EXPECT_THAT([&] { ReadColmapModel(dir / "m"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("exceeds the file size")));
  // Extra bytes are a sign of a different layout.
  WriteColmapModel(dir / "m", RandomModel(), ColmapModelFormat::kBinary);
  std::ofstream(dir / "m/points3D.bin", std::ios::app | std::ios::binary) << "xyz";
  EXPECT_THAT([&] { ReadColmapModel(dir / "m"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("unexpected trailing bytes")));
}

TEST(ColmapModelIoTest, MissingModelIsNamed) {
  testing::TempDir dir;
  EXPECT_THAT([&] { ReadColmapModel(dir.path()); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("no COLMAP model")));
}

TEST(ColmapModelIoTest, NamesWithSpacesAreNotWritten) {
  testing::TempDir dir;
  ColmapModel m = RandomModel();
  m.images.begin()->second.name = "a b.jpg";
  EXPECT_THROW(WriteColmapModel(dir / "m", m, ColmapModelFormat::kText), InputError);
}

}  // namespace
}  // namespace proca
