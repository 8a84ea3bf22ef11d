#include "dataset/pose_list_io.h"

#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "support/error_of.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

using ::testing::HasSubstr;

std::vector<NamedPose> RandomPoses(int n) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0, 1);
  std::vector<NamedPose> out;
  for (int i = 0; i < n; ++i) {
    out.push_back({"img_" + std::to_string(10000 + i) + "_c0_1303398474779439us.jpg",
                   Pose(Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)),
                        Eigen::Vector3d(g(rng), g(rng), g(rng)) * 100)});
  }
  return out;
}

void ExpectSame(const std::vector<NamedPose>& a, const std::vector<NamedPose>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].name, b[i].name);
    // Shortest round-trip text; only re-normalisation may touch the last bit.
    EXPECT_LT((a[i].pose.Quaternion().coeffs() - b[i].pose.Quaternion().coeffs()).norm(), 1e-15);
    EXPECT_LT((a[i].pose.Translation() - b[i].pose.Translation()).norm(), 1e-9);
  }
}

// Reads `content` as a pose list and returns the error message.
std::string ErrorOf(const std::string& content, PoseListKind kind = PoseListKind::kCameraCenter) {
  return testing::FileErrorOf("poses.txt", content, [&](const std::filesystem::path& p) { ReadPoseList(p, kind); });
}

TEST(PoseListIoTest, CmuGroundTruthRoundTrip) {
  testing::TempDir dir;
  const std::vector<NamedPose> poses = RandomPoses(50);
  WriteCmuPoses(dir / "gt.txt", poses);
  ExpectSame(ReadCmuPoses(dir / "gt.txt"), poses);
}

TEST(PoseListIoTest, SubmissionRoundTrip) {
  testing::TempDir dir;
  const std::vector<NamedPose> poses = RandomPoses(50);
  WriteSubmission(dir / "sub.txt", poses);
  ExpectSame(ReadSubmission(dir / "sub.txt"), poses);
}

TEST(PoseListIoTest, GroundTruthStoresTheCentreAndSubmissionTheTranslation) {
  testing::TempDir dir;
  const Pose p = Pose::FromCenter(Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY())),
                                  {10, 20, 30});
  const std::vector<NamedPose> poses = {{"a.jpg", p}};
  WriteCmuPoses(dir / "gt.txt", poses);
  WriteSubmission(dir / "sub.txt", poses);
  // A ground-truth file read as a submission is a different pose.
  const Pose as_translation = ReadSubmission(dir / "gt.txt")[0].pose;
  EXPECT_LT((as_translation.Translation() - Eigen::Vector3d(10, 20, 30)).norm(), 1e-12);
  EXPECT_LT((ReadCmuPoses(dir / "gt.txt")[0].pose.Center() - Eigen::Vector3d(10, 20, 30)).norm(),
            1e-12);
  EXPECT_LT((ReadSubmission(dir / "sub.txt")[0].pose.Center() - Eigen::Vector3d(10, 20, 30)).norm(),
            1e-12);
}

TEST(PoseListIoTest, ReadsTheDatasetsOwnLineFormat) {
  testing::TempDir dir;
  const auto path = dir.Write(
      "gt.txt",
      "img_00122_c1_1303398474779439us.jpg 0.636039 0.365001 -0.344379 -0.590101 "
      "-227.145 -34.7834 9.7381\n"
      "\n# a comment line\n"
      "img_00123_c1_1303398474850123us.jpg\t1 0 0 0  1.5 -2 3e1\r\n");
  const std::vector<NamedPose> poses = ReadCmuPoses(path);
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_EQ(poses[1].name, "img_00123_c1_1303398474850123us.jpg");
  EXPECT_LT((poses[1].pose.Center() - Eigen::Vector3d(1.5, -2, 30)).norm(), 1e-12);
  EXPECT_LT((poses[0].pose.Center() - Eigen::Vector3d(-227.145, -34.7834, 9.7381)).norm(), 1e-9);
}

TEST(PoseListIoTest, SubmissionNamesAreWrittenBare) {
  testing::TempDir dir;
  WriteSubmission(dir / "sub.txt", {{"slice2/query/img_1.jpg", Pose()}});
  EXPECT_EQ(ReadSubmission(dir / "sub.txt")[0].name, "img_1.jpg");
  EXPECT_THROW(WriteSubmission(dir / "sub2.txt", {{"a/x.jpg", Pose()}, {"b/x.jpg", Pose()}}),
               InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "sub2.txt"));
}

TEST(PoseListIoTest, NonUnitQuaternionIsNormalised) {
  testing::TempDir dir;
  const auto path = dir.Write("gt.txt", "a.jpg 2 0 0 0 1 2 3\n");
  const Pose p = ReadCmuPoses(path)[0].pose;
  EXPECT_DOUBLE_EQ(p.Quaternion().norm(), 1.0);
  EXPECT_LT((p.Center() - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
}

TEST(PoseListIoTest, BadLinesNameFileAndLine) {
  struct Case {
    std::string text, message;
    PoseListKind kind = PoseListKind::kCameraCenter;
  };
  const Case cases[] = {
      {"a.jpg 1 0 0 0 1 2 3\nb.jpg 1 0 0 0 1 2\n", ":2: expected 8 fields (name qw qx qy qz cx cy cz), got 7"},
      {"# header\na.jpg 1 0 0 zero 1 2 3\n", ":2: qz is not a number: 'zero'"},
      {"a.jpg 1 0 0 0 nan 2 3\n", ":1: cx is not finite: 'nan'"},
      {"a.jpg 1 0 0 0 1 inf 3\n", ":1: ty is not finite: 'inf'", PoseListKind::kTranslation},
      {"a.jpg 1 0 0 0 1 2 3\n\nb.jpg 0 0 0 0 1 2 3\n", ":3: zero quaternion"},
      {"a.jpg 1 0 0 0 1 2 3\na.jpg 1 0 0 0 1 2 3\n", ":2: image 'a.jpg' listed twice"},
      {"a.jpg 1 0 0 0 1 2 3 4\n", ":1: expected 8 fields"},
      {"a.jpg 1 0 0 0 1.5.2 2 3\n", ":1: cx is not a number"},
  };
  for (const Case& c : cases) EXPECT_THAT(ErrorOf(c.text, c.kind), HasSubstr(c.message)) << c.text;
}

TEST(PoseListIoTest, MissingFileIsNamed) {
  try {
    ReadCmuPoses("/nonexistent/gt.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/gt.txt: cannot open"));
  }
}

TEST(PoseListIoTest, NonFinitePoseIsNotWritten) {
  testing::TempDir dir;
  const Pose bad(Eigen::Quaterniond::Identity(), Eigen::Vector3d(NAN, 0, 0));
  EXPECT_THROW(WriteSubmission(dir / "sub.txt", {{"a.jpg", bad}}), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "sub.txt"));
}

}  // namespace
}  // namespace proca
