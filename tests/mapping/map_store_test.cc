#include "mapping/map_store.h"

#include <fstream>
#include <random>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

ReferenceMap SmallMap() {
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> px(0, 500);
  ReferenceMap m;
  m.enu_origin = GeodeticPoint{40.44, -79.99, 230};
  m.cameras.push_back({"c0", Camera(CameraModel::kPinhole, 512, 384, {434.5, 433.0, 263.0, 210.0})});
  m.cameras.push_back({"c1", Camera(CameraModel::kOpenCV, 512, 384, {436, 438, 264, 198, -0.1, 0.02, 0, 0})});
  for (int i = 0; i < 3; ++i) {
    MapImage im;
    im.name = "img_" + std::to_string(i) + ".jpg";
    im.camera = static_cast<std::uint32_t>(i % 2);
    im.pose = Pose(Eigen::Quaterniond(1, 0.1 * i, 0, 0), Eigen::Vector3d(i, 2, 3));
    for (int k = 0; k < 10; ++k) {
      im.keypoints.emplace_back(px(rng), px(rng));
      for (int d = 0; d < 128; ++d) im.descriptors.push_back(static_cast<std::uint8_t>(rng() % 256));
      im.point_of_keypoint.push_back(k < 4 ? k : kNoMapPoint);
    }
    m.images.push_back(im);
  }
  for (int k = 0; k < 4; ++k) {
    MapPoint p;
    p.xyz = Eigen::Vector3d(k, -k, 10 + k);
    p.rgb = {10, 20, static_cast<std::uint8_t>(k)};
    p.error = 0.25f * k;
    for (std::uint32_t i = 0; i < 3; ++i) p.track.push_back({i, static_cast<std::uint32_t>(k)});
    m.points.push_back(p);
  }
  return m;
}

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(MapStoreTest, RoundTripIsByteExact) {
  testing::TempDir dir;
  const ReferenceMap m = SmallMap();
  SaveReferenceMap(dir / "a.proca", m);
  const ReferenceMap back = LoadReferenceMap(dir / "a.proca");
  SaveReferenceMap(dir / "b.proca", back);
  EXPECT_TRUE(Bytes(dir / "a.proca") == Bytes(dir / "b.proca"));  // (not EXPECT_EQ: binary)
  ASSERT_EQ(back.images.size(), 3u);
  EXPECT_EQ(back.images[2].descriptors, m.images[2].descriptors);
  EXPECT_EQ(back.images[1].point_of_keypoint, m.images[1].point_of_keypoint);
  EXPECT_EQ(back.cameras[1].camera, m.cameras[1].camera);
  EXPECT_EQ(back.cameras[1].key, "c1");
  ASSERT_TRUE(back.enu_origin.has_value());
  EXPECT_EQ(back.enu_origin->longitude_deg, -79.99);
  EXPECT_EQ(back.points[3].track.size(), 3u);
}

TEST(MapStoreTest, TruncatedCorruptedOrForeignFilesAreRefused) {
  testing::TempDir dir;
  SaveReferenceMap(dir / "m.proca", SmallMap());
  const std::string good = Bytes(dir / "m.proca");
  const auto expect_error = [&](const std::string& bytes, const std::string& message) {
    std::ofstream(dir / "bad.proca", std::ios::binary) << bytes;
    EXPECT_THAT([&] { LoadReferenceMap(dir / "bad.proca"); },
                ::testing::ThrowsMessage<InputError>(HasSubstr(message)));
  };
  expect_error(good.substr(0, good.size() - 7), "truncated");
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x40;
  expect_error(flipped, "checksum mismatch");
  std::string newer = good;
  newer[8] = 9;
  expect_error(newer, "map store version 9");
  expect_error("hello", "not a proca map store");
  expect_error(good + "garbage", "has 7 bytes after its end");
  EXPECT_THAT([&] { LoadReferenceMap(dir / "missing.proca"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("cannot open map store")));
  fs::create_directories(dir / "folder.proca");
  EXPECT_THAT([&] { LoadReferenceMap(dir / "folder.proca"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("folder.proca: is a folder, not a map store file")));
}

TEST(MapStoreTest, InconsistentMapsAreNotWritten) {
  testing::TempDir dir;
  ReferenceMap m = SmallMap();
  m.images[0].point_of_keypoint[0] = 99;
  EXPECT_THROW(SaveReferenceMap(dir / "m.proca", m), InputError);
  EXPECT_FALSE(fs::exists(dir / "m.proca"));
}

TEST(MapStoreTest, StatsRecomputeTheReprojectionError) {
  ReferenceMap m = SmallMap();
  // Place each keypoint of point 0 exactly where it projects, 1 px off for point 1.
  for (std::size_t p = 0; p < 2; ++p) {
    for (const MapTrackElement& e : m.points[p].track) {
      MapImage& im = m.images[e.image];
      const auto px = m.cameras[im.camera].camera.Project(im.pose.Transform(m.points[p].xyz));
      ASSERT_TRUE(px.has_value());
      im.keypoints[e.keypoint] = (px->cast<float>() + Eigen::Vector2f(p == 1 ? 1.0f : 0.0f, 0));
    }
  }
  m.points.resize(2);
  for (MapImage& im : m.images) {
    for (auto& k : im.point_of_keypoint) {
      if (k >= 2) k = kNoMapPoint;
    }
  }
  const MapStats s = ComputeMapStats(m);
  EXPECT_EQ(s.points, 2u);
  EXPECT_EQ(s.observations, 6u);
  EXPECT_NEAR(s.mean_track_length, 3.0, 1e-12);
  EXPECT_NEAR(s.mean_reprojection_error_px, 0.5, 1e-3);
}

}  // namespace
}  // namespace proca
