// kapture and pose-list exports of a small map with a localized query:
// read back, every pose equals what went in to 1e-9; the files follow
// kapture's layout; bad input is refused without touching an existing folder.
#include "mapping/map_export.h"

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

struct Fixture {
  ReferenceMap map;
  std::vector<ExportQuery> queries;
};

Fixture MakeFixture(const testing::TempDir& dir) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> px(0, 500);
  Fixture f;
  f.map.cameras.push_back({"c0", Camera(CameraModel::kPinhole, 512, 384, {434.5, 433.0, 263.0, 210.0})});
  f.map.cameras.push_back({"c1", Camera(CameraModel::kOpenCV, 512, 384, {436, 438, 264, 198, -0.1, 0.02, 0, 0})});
  for (int i = 0; i < 3; ++i) {
    MapImage im;
    im.name = "img_" + std::to_string(i) + ".jpg";
    dir.Write("refs/" + im.name, "jpeg " + std::to_string(i));
    im.camera = static_cast<std::uint32_t>(i % 2);
    im.pose = Pose(Eigen::Quaterniond(1, 0.1 * i, -0.3, 0.2).normalized(), Eigen::Vector3d(i + 0.1, 2.7, -3.3));
    for (int k = 0; k < 5; ++k) {
      im.keypoints.emplace_back(px(rng), px(rng));
      for (int d = 0; d < 128; ++d) im.descriptors.push_back(static_cast<std::uint8_t>(rng() % 256));
      im.point_of_keypoint.push_back(k < 2 ? k : kNoMapPoint);
    }
    f.map.images.push_back(im);
  }
  for (int k = 0; k < 2; ++k) {
    MapPoint p;
    p.xyz = Eigen::Vector3d(k + 0.5, -k, 10 + k);
    p.rgb = {10, 20, static_cast<std::uint8_t>(k)};
    for (std::uint32_t i = 0; i < 3; ++i) p.track.push_back({i, static_cast<std::uint32_t>(k)});
    f.map.points.push_back(p);
  }
  dir.Write("q/query_0.jpg", "jpeg q");
  f.queries.push_back({"query_0.jpg", dir / "q/query_0.jpg", "c0", f.map.cameras[0].camera,
                       Pose(Eigen::Quaterniond(0.9, 0.1, 0.3, -0.2).normalized(), Eigen::Vector3d(-1.25, 0.5, 7))});
  return f;
}

std::string Text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void ExpectSamePose(const Pose& a, const Pose& b) {
  EXPECT_LT(a.Quaternion().angularDistance(b.Quaternion()), 1e-9);
  EXPECT_LT((a.Translation() - b.Translation()).norm(), 1e-9);
}

TEST(MapExportTest, KaptureReadsBackWithTheSamePosesAndFollowsTheLayout) {
  testing::TempDir dir;
  const Fixture f = MakeFixture(dir);
  WriteKapture(f.map, dir / "refs", f.queries, dir / "k");
  const std::map<std::string, Pose> back = ReadKaptureImagePoses(dir / "k");
  ASSERT_EQ(back.size(), 4u);
  for (const MapImage& im : f.map.images) ExpectSamePose(back.at("mapping/" + im.name), im.pose);
  ExpectSamePose(back.at("query/query_0.jpg"), f.queries[0].pose);
  EXPECT_FALSE(fs::exists(dir / "k.partial"));
  const std::string sensors = Text(dir / "k/sensors/sensors.txt");
  EXPECT_EQ(sensors.rfind("# kapture format: 1.1\n", 0), 0u);
  EXPECT_THAT(sensors, HasSubstr("map_c1, c1, camera, OPENCV, 512, 384, 436, 438, 264, 198, -0.1, 0.02, 0, 0\n"));
  EXPECT_THAT(sensors, HasSubstr("query_c0, c0, camera, PINHOLE, 512, 384, 434.5, 433, 263, 210\n"));
  // Images linked, keypoints as float32 pairs, descriptors as uint8 x 128.
  EXPECT_EQ(Text(dir / "k/sensors/records_data/mapping/img_1.jpg"), "jpeg 1");
  EXPECT_TRUE(fs::is_symlink(dir / "k/sensors/records_data/query/query_0.jpg"));
  EXPECT_EQ(fs::file_size(dir / "k/reconstruction/keypoints/RootSIFT/mapping/img_2.jpg.kpt"), 5u * 2 * 4);
  EXPECT_EQ(fs::file_size(dir / "k/reconstruction/descriptors/RootSIFT/mapping/img_2.jpg.desc"), 5u * 128);
  EXPECT_THAT(Text(dir / "k/reconstruction/descriptors/RootSIFT/descriptors.txt"),
              HasSubstr("RootSIFT, uint8, 128, RootSIFT, L2\n"));
  EXPECT_THAT(Text(dir / "k/reconstruction/points3d.txt"), HasSubstr("# X, Y, Z, R, G, B\n0.5, 0, 10, 10, 20, 0\n"));
  EXPECT_THAT(Text(dir / "k/reconstruction/observations.txt"),
              HasSubstr("1, RootSIFT, mapping/img_0.jpg, 1, mapping/img_1.jpg, 1, mapping/img_2.jpg, 1\n"));
}

TEST(MapExportTest, PoseListReadsBackWithTheSamePoses) {
  testing::TempDir dir;
  const Fixture f = MakeFixture(dir);
  WritePoseList(f.map, dir / "refs", f.queries, dir / "l");
  const std::map<std::string, Pose> refs = ReadPoseList(dir / "l/reference.txt");
  ASSERT_EQ(refs.size(), 3u);
  for (const MapImage& im : f.map.images)
    ExpectSamePose(refs.at(fs::absolute(dir / "refs" / im.name).string()), im.pose);
  const std::map<std::string, Pose> queries = ReadPoseList(dir / "l/query.txt");
  ASSERT_EQ(queries.size(), 1u);
  ExpectSamePose(queries.begin()->second, f.queries[0].pose);
  EXPECT_THAT(Text(dir / "l/cameras.txt"), HasSubstr("/query_0.jpg PINHOLE 512 384 434.5 433 263 210\n"));
}

TEST(MapExportTest, BadInputIsRefusedAndNothingIsReplaced) {
  testing::TempDir dir;
  Fixture f = MakeFixture(dir);
  dir.Write("taken/keep.txt", "mine");
  EXPECT_THROW(WriteKapture(f.map, dir / "refs", f.queries, dir / "taken"), InputError);
  EXPECT_THROW(WritePoseList(f.map, dir / "refs", f.queries, dir / "taken"), InputError);
  EXPECT_EQ(Text(dir / "taken/keep.txt"), "mine");
  f.queries[0].name = "a,b.jpg";
  try {
    WriteKapture(f.map, dir / "refs", f.queries, dir / "k");
    FAIL() << "a name with a comma was written";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("holds a comma"));
  }
  EXPECT_FALSE(fs::exists(dir / "k"));
  f.queries[0].name = "query_0.jpg";
  f.queries[0].image = dir / "missing.jpg";
  EXPECT_THROW(WriteKapture(f.map, dir / "refs", f.queries, dir / "k2"), InputError);
  EXPECT_FALSE(fs::exists(dir / "k2"));
  EXPECT_FALSE(fs::exists(dir / "k2.partial"));  // a failed export leaves nothing behind
}

}  // namespace
}  // namespace proca
