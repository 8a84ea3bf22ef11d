#include "geometry/camera.h"

#include <cmath>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"

namespace proca {
namespace {

using ::testing::HasSubstr;

// CMU-Seasons' OPENCV intrinsics of camera c0 (docs/cmu-seasons.md).
Camera CmuC0() {
  return Camera(CameraModel::kOpenCV, 1024, 768,
                {868.993378, 866.063001, 525.942323, 420.042529, -0.399431, 0.188924, 0.000153,
                 0.000571});
}

std::vector<Camera> OneCameraPerModel() {
  return {
      Camera(CameraModel::kSimplePinhole, 640, 480, {500, 320, 240}),
      Camera(CameraModel::kPinhole, 640, 480, {510, 490, 322, 238}),
      Camera(CameraModel::kSimpleRadial, 640, 480, {500, 320, 240, -0.08}),
      Camera(CameraModel::kRadial, 640, 480, {500, 320, 240, -0.12, 0.03}),
      CmuC0(),
  };
}

TEST(CameraModelTest, NamesIdsAndParameterCountsFollowColmap) {
  EXPECT_EQ(CameraModelFromName("SIMPLE_PINHOLE"), CameraModel::kSimplePinhole);
  EXPECT_EQ(CameraModelFromName("PINHOLE"), CameraModel::kPinhole);
  EXPECT_EQ(CameraModelFromName("SIMPLE_RADIAL"), CameraModel::kSimpleRadial);
  EXPECT_EQ(CameraModelFromName("RADIAL"), CameraModel::kRadial);
  EXPECT_EQ(CameraModelFromName("OPENCV"), CameraModel::kOpenCV);
  // COLMAP's numeric ids, as cameras.bin and database.db store them.
  EXPECT_EQ(CameraModelFromId(0), CameraModel::kSimplePinhole);
  EXPECT_EQ(CameraModelFromId(1), CameraModel::kPinhole);
  EXPECT_EQ(CameraModelFromId(2), CameraModel::kSimpleRadial);
  EXPECT_EQ(CameraModelFromId(3), CameraModel::kRadial);
  EXPECT_EQ(CameraModelFromId(4), CameraModel::kOpenCV);
  EXPECT_EQ(CameraModelNumParams(CameraModel::kSimplePinhole), 3u);
  EXPECT_EQ(CameraModelNumParams(CameraModel::kPinhole), 4u);
  EXPECT_EQ(CameraModelNumParams(CameraModel::kSimpleRadial), 4u);
  EXPECT_EQ(CameraModelNumParams(CameraModel::kRadial), 5u);
  EXPECT_EQ(CameraModelNumParams(CameraModel::kOpenCV), 8u);
  for (int id = 0; id < 5; ++id) {
    const CameraModel m = CameraModelFromId(id);
    EXPECT_EQ(CameraModelFromName(CameraModelName(m)), m);
  }
}

TEST(CameraModelTest, UnknownModelErrorListsTheKnownOnes) {
  try {
    CameraModelFromName("FISHEYE");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("FISHEYE"));
    EXPECT_THAT(e.what(), HasSubstr("SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV"));
  }
  EXPECT_THROW(CameraModelFromId(5), InputError);  // OPENCV_FISHEYE is not supported
}

TEST(CameraTest, RejectsInvalidParameters) {
  EXPECT_THROW(Camera(CameraModel::kPinhole, 640, 480, {500, 500, 320}), InputError);
  EXPECT_THROW(Camera(CameraModel::kPinhole, 0, 480, {500, 500, 320, 240}), InputError);
  EXPECT_THROW(Camera(CameraModel::kPinhole, 640, 480, {500, NAN, 320, 240}), InputError);
  EXPECT_THROW(Camera(CameraModel::kSimplePinhole, 640, 480, {-1, 320, 240}), InputError);
}

TEST(CameraTest, AccessorsReadEachModelsParameterOrder) {
  const Camera simple(CameraModel::kSimpleRadial, 640, 480, {500, 320, 240, 0.1});
  EXPECT_EQ(simple.FocalX(), 500);
  EXPECT_EQ(simple.FocalY(), 500);
  EXPECT_EQ(simple.PrincipalX(), 320);
  EXPECT_EQ(simple.PrincipalY(), 240);
  const Camera cmu = CmuC0();
  EXPECT_EQ(cmu.FocalX(), 868.993378);
  EXPECT_EQ(cmu.FocalY(), 866.063001);
  EXPECT_EQ(cmu.PrincipalX(), 525.942323);
  EXPECT_EQ(cmu.PrincipalY(), 420.042529);
  EXPECT_TRUE(cmu.HasDistortion());
  EXPECT_FALSE(Camera(CameraModel::kPinhole, 1, 1, {1, 1, 0, 0}).HasDistortion());
}

TEST(CameraTest, PinholeProjectionMatchesHandComputation) {
  const Camera cam(CameraModel::kPinhole, 640, 480, {500, 400, 320, 240});
  const auto px = cam.Project({1.0, -0.5, 2.0});
  ASSERT_TRUE(px.has_value());
  EXPECT_DOUBLE_EQ(px->x(), 500 * 0.5 + 320);
  EXPECT_DOUBLE_EQ(px->y(), 400 * -0.25 + 240);
}

TEST(CameraTest, RadialDistortionMatchesHandComputation) {
  // RADIAL: d = u (1 + k1 r^2 + k2 r^4).
  const Camera cam(CameraModel::kRadial, 640, 480, {500, 320, 240, -0.1, 0.02});
  const Eigen::Vector2d u(0.3, 0.4);  // r^2 = 0.25
  const double radial = 1 - 0.1 * 0.25 + 0.02 * 0.0625;
  const Eigen::Vector2d d = cam.Distort(u);
  EXPECT_DOUBLE_EQ(d.x(), 0.3 * radial);
  EXPECT_DOUBLE_EQ(d.y(), 0.4 * radial);
}

TEST(CameraTest, OpenCvTangentialDistortionMatchesHandComputation) {
  const Camera cam(CameraModel::kOpenCV, 640, 480, {500, 500, 320, 240, 0, 0, 0.01, -0.02});
  const double x = 0.2, y = -0.1, r2 = x * x + y * y;
  const Eigen::Vector2d d = cam.Distort({x, y});
  EXPECT_NEAR(d.x(), x + 2 * 0.01 * x * y + -0.02 * (r2 + 2 * x * x), 1e-15);
  EXPECT_NEAR(d.y(), y + 0.01 * (r2 + 2 * y * y) + 2 * -0.02 * x * y, 1e-15);
}

TEST(CameraTest, PointsBehindTheCameraDoNotProject) {
  const Camera cam = CmuC0();
  EXPECT_FALSE(cam.Project({0, 0, 0}).has_value());
  EXPECT_FALSE(cam.Project({1, 1, -3}).has_value());
}

TEST(CameraTest, ProjectUnprojectRoundTripForEveryModel) {
  std::mt19937 rng(7);
  for (const Camera& cam : OneCameraPerModel()) {
    SCOPED_TRACE(std::string(CameraModelName(cam.model())));
    std::uniform_real_distribution<double> ux(0, cam.width()), uy(0, cam.height());
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector2d px(ux(rng), uy(rng));
      const auto bearing = cam.Unproject(px);
      ASSERT_TRUE(bearing.has_value());
      EXPECT_NEAR(bearing->norm(), 1.0, 1e-12);
      EXPECT_GT(bearing->z(), 0);
      const auto back = cam.Project(*bearing * 17.0);
      ASSERT_TRUE(back.has_value());
      EXPECT_LT((*back - px).norm(), 1e-6);
    }
  }
}

TEST(CameraTest, DistortUndistortRoundTripForEveryModel) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (const Camera& cam : OneCameraPerModel()) {
    SCOPED_TRACE(std::string(CameraModelName(cam.model())));
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector2d undistorted(u(rng), u(rng));
      const auto back = cam.Undistort(cam.Distort(undistorted));
      ASSERT_TRUE(back.has_value());
      EXPECT_LT((*back - undistorted).norm(), 1e-9);
    }
  }
}

TEST(CameraTest, CmuOpenCvRoundTripIsBelowAMicropixelOverTheWholeImage) {
  const Camera cam = CmuC0();
  double worst = 0;
  // Every pixel centre plus the image's outer boundary.
  for (int y = 0; y <= cam.height(); ++y) {
    for (int x = 0; x <= cam.width(); ++x) {
      for (const Eigen::Vector2d& px : {Eigen::Vector2d(x + 0.5, y + 0.5), Eigen::Vector2d(x, y)}) {
        const auto n = cam.ImageToNormalized(px);
        ASSERT_TRUE(n.has_value()) << "undistortion failed at " << px.transpose();
        worst = std::max(worst, (cam.NormalizedToImage(*n) - px).norm());
      }
    }
  }
  EXPECT_LE(worst, 1e-6);
}

TEST(CameraTest, UndistortReportsFailureWhereTheModelCannotBeInverted) {
  // With k1 < 0 alone, r (1 + k1 r^2) peaks at r = 1/sqrt(-3 k1); distorted
  // radii above that peak have no preimage.
  const Camera cam(CameraModel::kSimpleRadial, 640, 480, {500, 320, 240, -0.3});
  const double r_peak = 1.0 / std::sqrt(0.9);
  const double d_peak = r_peak * (1 - 0.3 * r_peak * r_peak);
  EXPECT_FALSE(cam.Undistort({d_peak * 1.5, 0}).has_value());
  EXPECT_TRUE(cam.Undistort({d_peak * 0.5, 0}).has_value());
  EXPECT_FALSE(cam.Undistort({NAN, 0}).has_value());
}

TEST(CameraTest, RescaledScalesFocalAndPrincipalPoint) {
  const Camera half = CmuC0().Rescaled(512, 384);
  EXPECT_DOUBLE_EQ(half.FocalX(), 868.993378 / 2);
  EXPECT_DOUBLE_EQ(half.FocalY(), 866.063001 / 2);
  EXPECT_DOUBLE_EQ(half.PrincipalX(), 525.942323 / 2);
  EXPECT_DOUBLE_EQ(half.PrincipalY(), 420.042529 / 2);
  EXPECT_EQ(half.params()[4], -0.399431);  // distortion is scale-free
  // A point projects to half the pixel coordinates (top-left corner origin).
  const Eigen::Vector3d p(0.4, -0.2, 3);
  EXPECT_LT((*half.Project(p) - *CmuC0().Project(p) / 2).norm(), 1e-9);
  EXPECT_THROW(Camera(CameraModel::kSimplePinhole, 640, 480, {500, 320, 240}).Rescaled(320, 480),
               InputError);
}

}  // namespace
}  // namespace proca
