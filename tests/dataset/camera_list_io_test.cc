#include "dataset/camera_list_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "support/error_of.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

using ::testing::HasSubstr;

constexpr const char* kCmuIntrinsics =
    "# Camera list with one line of data per camera:\n"
    "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
    "c0 OPENCV 1024 768 868.993378 866.063001 525.942323 420.042529 -0.399431 0.188924 "
    "0.000153 0.000571\n"
    "c1 OPENCV 1024 768 873.382641 876.489513 529.324138 397.272397 -0.397066 0.181925 "
    "0.000176 -0.000579\n";

std::string ErrorOf(const std::string& content) {
  return testing::FileErrorOf("cams.txt", content, [](const std::filesystem::path& p) { ReadCameraList(p); });
}

TEST(CameraListIoTest, ReadsCmuIntrinsics) {
  testing::TempDir dir;
  const auto cams = ReadIntrinsics(dir.Write("intrinsics.txt", kCmuIntrinsics));
  ASSERT_EQ(cams.size(), 2u);
  const Camera& c1 = cams.at("c1");
  EXPECT_EQ(c1.model(), CameraModel::kOpenCV);
  EXPECT_EQ(c1.width(), 1024);
  EXPECT_EQ(c1.height(), 768);
  EXPECT_EQ(c1.params()[0], 873.382641);
  EXPECT_EQ(c1.params()[7], -0.000579);
}

TEST(CameraListIoTest, RoundTripForEveryModel) {
  testing::TempDir dir;
  const std::vector<NamedCamera> cams = {
      {"q/a.jpg", Camera(CameraModel::kSimplePinhole, 640, 480, {500.25, 320, 240})},
      {"q/b.jpg", Camera(CameraModel::kPinhole, 1024, 768, {868.99, 866.06, 525.94, 420.04})},
      {"q/c.jpg", Camera(CameraModel::kSimpleRadial, 512, 384, {400.1, 256, 192, -0.1})},
      {"q/d.jpg", Camera(CameraModel::kRadial, 512, 384, {400.1, 256, 192, -0.1, 0.01})},
      {"q/e.jpg", Camera(CameraModel::kOpenCV, 1024, 768,
                         {868.993378, 866.063001, 525.942323, 420.042529, -0.399431, 0.188924,
                          0.000153, 0.000571})},
  };
  WriteCameraList(dir / "queries.txt", cams, "hloc query list");
  const std::vector<NamedCamera> back = ReadQueryList(dir / "queries.txt");
  ASSERT_EQ(back.size(), cams.size());
  for (std::size_t i = 0; i < cams.size(); ++i) {
    EXPECT_EQ(back[i].name, cams[i].name);
    EXPECT_EQ(back[i].camera, cams[i].camera);
  }
}

TEST(CameraListIoTest, BadLinesNameFileAndLine) {
  const std::pair<std::string, std::string> cases[] = {
      {"c0 FISHEYE 1024 768 1 2 3\n",
       ":1: unknown camera model 'FISHEYE' (known: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV)"},
      {"# c\nc0 PINHOLE 1024 768 1 2 3\n", ":2: PINHOLE takes 4 parameters (fx, fy, cx, cy), got 3"},
      {"c0 PINHOLE 1024.5 768 1 2 3 4\n", ":1: width is not an integer"},
      {"c0 PINHOLE 0 768 1 2 3 4\n", ":1: image size 0x768 is not valid"},
      {"c0 PINHOLE 10 768 1 x 3 4\n", ":1: camera parameter is not a number: 'x'"},
      {"c0 PINHOLE 10 768 1 inf 3 4\n", ":1: camera parameter is not finite"},
      {"c0 PINHOLE 10 768 -1 1 3 4\n", ":1: focal length must be positive"},
      {"c0 PINHOLE\n", ":1: expected at least 4 fields"},
      {"c0 SIMPLE_PINHOLE 1 1 1 0 0\nc0 SIMPLE_PINHOLE 1 1 1 0 0\n", ":2: 'c0' listed twice"},
  };
  for (const auto& [text, message] : cases) EXPECT_THAT(ErrorOf(text), HasSubstr(message)) << text;
}

// Distortion that is no lens is refused where the camera is read, not
// discovered as a pose hundreds of metres off.
TEST(CameraListIoTest, ImplausibleDistortionIsRefused) {
  EXPECT_THAT(ErrorOf("c0 OPENCV 1024 768 869 866 526 420 1e6 0 0 0\n"), HasSubstr(":1: the distortion"));
  EXPECT_THAT(ErrorOf("c0 SIMPLE_RADIAL 1024 768 500 512 384 -1.5\n"),
              HasSubstr(":1: the distortion"));
  // CMU-Seasons' own cameras pass.
  EXPECT_EQ(ErrorOf("c0 OPENCV 1024 768 868.993378 866.063001 525.942323 420.042529 -0.399431 0.188924 0.000153 "
                    "0.000571\n"),
            "no error");
}

TEST(CameraListIoTest, EmptyIntrinsicsAreAnError) {
  testing::TempDir dir;
  EXPECT_THROW(ReadIntrinsics(dir.Write("intrinsics.txt", "# nothing\n")), InputError);
}

}  // namespace
}  // namespace proca
