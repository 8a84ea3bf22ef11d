#include "localization/query_rig.h"

#include <functional>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "geometry/pose_error.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

using ::testing::HasSubstr;

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(QueryRigTest, ReadsARigFile) {
  testing::TempDir dir;
  const auto file = dir.Write("rig.txt", "c0 1 0 0 0 0 0 0\nc1 0 0 1 0 0.7 0 0\n");
  const QueryRig rig = ReadRigFile(file);
  ASSERT_EQ(rig.cam_from_rig.size(), 2u);
  EXPECT_EQ(rig.frames_measured, 0);
  EXPECT_NEAR(rig.cam_from_rig.at("c1").Translation().x(), 0.7, 1e-12);
}

TEST(QueryRigTest, RigFileErrorsNameTheLine) {
  testing::TempDir dir;
  const std::string short_line = dir.Write("a.txt", "c0 1 0 0 0 0 0 0\nc1 1 0 0 0 0.7 0\n").string();
  EXPECT_THAT(ErrorOf([&] { ReadRigFile(short_line); }), HasSubstr(short_line + ":2: expected 8 fields"));
  const std::string word = dir.Write("b.txt", "c0 1 0 0 0 0 0 0\nc1 1 0 0 0 x 0 0\n").string();
  EXPECT_THAT(ErrorOf([&] { ReadRigFile(word); }), HasSubstr(word + ":2:"));
  const std::string twice = dir.Write("c.txt", "c0 1 0 0 0 0 0 0\nc0 1 0 0 0 0 0 0\n").string();
  EXPECT_THAT(ErrorOf([&] { ReadRigFile(twice); }), HasSubstr(twice + ":2: image 'c0' listed twice"));
  const std::string alone = dir.Write("d.txt", "c0 1 0 0 0 0 0 0\n").string();
  EXPECT_THAT(ErrorOf([&] { ReadRigFile(alone); }), HasSubstr(alone + ": a rig needs at least two cameras"));
  EXPECT_THAT(ErrorOf([&] { ReadRigFile(dir / "missing.txt"); }), HasSubstr("missing.txt"));
}

// Three frames of a rig whose second camera looks the other way, 0.7 m to
// the side, on a vehicle that drives and turns.
ReferenceMap RigMap(bool with_second_camera) {
  ReferenceMap map;
  const Camera camera(CameraModel::kPinhole, 640, 480, {500, 500, 320, 240});
  map.cameras = {{"c0", camera}, {"c1", camera}};
  const Pose c1_from_c0(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY())),
                        Eigen::Vector3d(0.7, 0, 0.1));
  for (int f = 0; f < 3; ++f) {
    const Pose c0 = Pose::FromCenter(Eigen::Quaterniond(Eigen::AngleAxisd(0.2 * f, Eigen::Vector3d::UnitY())),
                                     Eigen::Vector3d(3.0 * f, 0, 1.0 * f));
    const std::string time = std::to_string(1000000 + 350000 * f) + "us.jpg";
    map.images.push_back({"img_0000" + std::to_string(f) + "_c0_" + time, 0, c0, {}, {}, {}});
    if (with_second_camera)
      map.images.push_back({"img_0000" + std::to_string(f) + "_c1_" + time, 1, c1_from_c0 * c0, {}, {}, {}});
  }
  return map;
}

TEST(QueryRigTest, MeasuresTheRigOnTheMap) {
  const QueryRig rig = MeasureRig(RigMap(true));
  EXPECT_EQ(rig.frames_measured, 3);
  ASSERT_EQ(rig.cam_from_rig.size(), 2u);
  EXPECT_NEAR(ComputePoseError(rig.cam_from_rig.at("c0"), Pose()).position_m, 0, 1e-12);
  const Pose expected(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY())),
                      Eigen::Vector3d(0.7, 0, 0.1));
  const PoseError e = ComputePoseError(rig.cam_from_rig.at("c1"), expected);
  EXPECT_LT(e.position_m, 1e-9);
  EXPECT_LT(e.rotation_deg, 1e-6);
}

TEST(QueryRigTest, AMapWithoutPairedFramesHasNoRig) {
  EXPECT_THAT(ErrorOf([] { MeasureRig(RigMap(false)); }), HasSubstr("no frame of the map holds two cameras"));
}

}  // namespace
}  // namespace proca
