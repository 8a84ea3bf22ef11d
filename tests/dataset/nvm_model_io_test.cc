#include "dataset/nvm_model_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "support/error_of.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

using ::testing::HasSubstr;

// Two cameras, then the points section proca does not read, then the
// end-of-models marker, as VisualSfM writes a model.
constexpr const char* kModel =
    "NVM_V3\n"
    "\n"
    "2\n"
    "database/img_00001_c0_1303398474779439us_rect.jpg 868.99 1 0 0 0 10 20 30 0 0\n"
    "img_00001_c1_1303398474779439us_rect.jpg 873.38 0.5 0.5 0.5 0.5 -1 -2 -3 0 0\n"
    "1\n"
    "1 2 3 255 0 0 2 0 5 10.5 -3.25 1 7 -1 2\n"
    "\n"
    "0\n";

TEST(NvmModelIoTest, ReadsNamesFocalLengthsAndWorldToCameraPosesFromCentres) {
  testing::TempDir dir;
  const NvmModel m = ReadNvmModel(dir.Write("m.nvm", kModel));
  EXPECT_FALSE(m.fixed_k.has_value());
  ASSERT_EQ(m.cameras.size(), 2u);
  EXPECT_EQ(m.cameras[0].name, "database/img_00001_c0_1303398474779439us_rect.jpg");
  EXPECT_DOUBLE_EQ(m.cameras[0].focal_px, 868.99);
  EXPECT_LT((m.cameras[0].pose.Center() - Eigen::Vector3d(10, 20, 30)).norm(), 1e-12);
  EXPECT_LT((m.cameras[0].pose.Translation() - Eigen::Vector3d(-10, -20, -30)).norm(), 1e-12);
  // The quaternion is world to camera, w first: (0.5, 0.5, 0.5, 0.5) turns x into y.
  const Pose& p = m.cameras[1].pose;
  EXPECT_LT((p.Quaternion() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  EXPECT_LT((p.Center() - Eigen::Vector3d(-1, -2, -3)).norm(), 1e-12);
  EXPECT_LT(p.Transform(Eigen::Vector3d(-1, -2, -3)).norm(), 1e-12);  // the centre maps to the camera origin
}

TEST(NvmModelIoTest, ReadsTheSharedCalibrationOfTheHeader) {
  testing::TempDir dir;
  const NvmModel m = ReadNvmModel(dir.Write("m.nvm", "NVM_V3 FixedK 868.99 525.94 866.06 420.04 0\n1\n"
                                                     "a.jpg 868.99 1 0 0 0 0 0 0 0 0\n"));
  ASSERT_TRUE(m.fixed_k.has_value());
  EXPECT_DOUBLE_EQ((*m.fixed_k)[0], 868.99);  // fx
  EXPECT_DOUBLE_EQ((*m.fixed_k)[1], 525.94);  // cx
  EXPECT_DOUBLE_EQ((*m.fixed_k)[2], 866.06);  // fy
  EXPECT_DOUBLE_EQ((*m.fixed_k)[3], 420.04);  // cy
}

TEST(NvmModelIoTest, BadModelsNameFileAndLine) {
  const std::pair<std::string, std::string> cases[] = {
      {"", ": empty file, not an NVM model"},
      {"NVM_V3_R9T\n1\n", ":1: NVM_V3_R9T (rotation matrices) is not read"},
      {"# comment\nply\n", ":2: not an NVM_V3 model (the first line is 'ply')"},
      {"NVM_V3 FixedK 1 2\n", ":1: expected 'NVM_V3' or 'NVM_V3 FixedK fx cx fy cy r'"},
      {"NVM_V3\n", ": no camera count after the header"},
      {"NVM_V3\ntwo\n", ":2: number of cameras is not an integer"},
      {"NVM_V3\n0\n", ":2: the model has no cameras"},
      {"NVM_V3\n2\na.jpg 1 1 0 0 0 0 0 0 0 0\n", ": ends after 1 of 2 camera lines"},
      {"NVM_V3\n1\na.jpg 1 1 0 0 0 0 0 0 0\n", ":3: expected 11 fields (name focal qw qx qy qz cx cy cz radial 0)"},
      {"NVM_V3\n1\na.jpg 0 1 0 0 0 0 0 0 0 0\n", ":3: focal length must be positive"},
      {"NVM_V3\n1\na.jpg 500 0 0 0 0 0 0 0 0 0\n", ":3: zero quaternion"},
      {"NVM_V3\n1\na.jpg 500 1 0 0 0 0 nan 0 0 0\n", ":3: cy is not finite"},
      {"NVM_V3\n2\na.jpg 500 1 0 0 0 0 0 0 0 0\na.jpg 500 1 0 0 0 0 0 0 0 0\n", ":4: image 'a.jpg' listed twice"},
  };
  const auto read = [](const std::filesystem::path& p) { ReadNvmModel(p); };
  for (const auto& [text, message] : cases) EXPECT_THAT(testing::FileErrorOf("m.nvm", text, read), HasSubstr(message));
}

}  // namespace
}  // namespace proca
