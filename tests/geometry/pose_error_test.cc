#include "geometry/pose_error.h"

#include <cmath>

#include <gtest/gtest.h>

namespace proca {
namespace {

Pose RotationAboutZ(double degrees, const Eigen::Vector3d& center) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(degrees * M_PI / 180, Eigen::Vector3d::UnitZ()));
  return Pose::FromCenter(q, center);
}

TEST(PoseErrorTest, NinetyDegreesAboutZAndAThreeFourFiveDisplacement) {
  const Pose gt = RotationAboutZ(0, {1, 2, 3});
  const Pose est = RotationAboutZ(90, {1 + 3, 2 + 4, 3});
  const PoseError e = ComputePoseError(est, gt);
  EXPECT_NEAR(e.position_m, 5.0, 1e-12);
  EXPECT_NEAR(e.rotation_deg, 90.0, 1e-12);
}

TEST(PoseErrorTest, PositionIsBetweenCentresNotTranslations) {
  // Same centre, different rotation: translations differ, position error 0.
  const Pose gt = RotationAboutZ(0, {10, 0, 0});
  const Pose est = RotationAboutZ(30, {10, 0, 0});
  ASSERT_GT((gt.Translation() - est.Translation()).norm(), 1.0);
  const PoseError e = ComputePoseError(est, gt);
  EXPECT_NEAR(e.position_m, 0.0, 1e-12);
  EXPECT_NEAR(e.rotation_deg, 30.0, 1e-10);
}

TEST(PoseErrorTest, RotationErrorAgreesWithTheTraceFormula) {
  const Eigen::Quaterniond qa(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Quaterniond qb(Eigen::AngleAxisd(-1.9, Eigen::Vector3d(-1, 0, 2).normalized()));
  const Pose a(qa, Eigen::Vector3d::Zero()), b(qb, Eigen::Vector3d::Zero());
  const double trace = (b.Rotation().transpose() * a.Rotation()).trace();
  const double expected = std::acos((trace - 1) / 2) * 180 / M_PI;
  EXPECT_NEAR(ComputePoseError(a, b).rotation_deg, expected, 1e-9);
  // Symmetric, and q and -q are the same rotation.
  EXPECT_NEAR(ComputePoseError(b, a).rotation_deg, expected, 1e-9);
}

TEST(PoseErrorTest, SmallRotationsKeepPrecision) {
  const Pose a = RotationAboutZ(0, {0, 0, 0});
  const Pose b = RotationAboutZ(1e-6, {0, 0, 0});
  EXPECT_NEAR(ComputePoseError(a, b).rotation_deg, 1e-6, 1e-12);
}

TEST(AccuracyTest, BothErrorsMustBeWithinAThreshold) {
  EXPECT_TRUE(IsWithin({0.25, 2.0}, kBenchmarkThresholds[0]));  // inclusive
  EXPECT_FALSE(IsWithin({0.26, 0.1}, kBenchmarkThresholds[0]));
  EXPECT_FALSE(IsWithin({0.01, 2.1}, kBenchmarkThresholds[0]));
  EXPECT_TRUE(IsWithin({0.01, 2.1}, kBenchmarkThresholds[1]));
}

TEST(AccuracyTest, MissingPosesAreFailuresAtEveryThreshold) {
  const std::vector<std::optional<PoseError>> errors = {
      PoseError{0.1, 1.0},   // fine
      PoseError{0.4, 4.0},   // medium
      PoseError{3.0, 9.0},   // coarse
      PoseError{0.1, 45.0},  // none
      std::nullopt,          // no pose
  };
  const Accuracy a = ComputeAccuracy(errors);
  EXPECT_EQ(a.num_queries, 5u);
  EXPECT_EQ(a.within, (std::vector<std::size_t>{1, 2, 3}));
  EXPECT_DOUBLE_EQ(a.Fraction(2), 0.6);
  EXPECT_EQ(a.ToString(), "20.0 / 40.0 / 60.0");
}

TEST(AccuracyTest, NoQueriesGiveZeroNotNan) {
  const Accuracy a = ComputeAccuracy({});
  EXPECT_EQ(a.Fraction(0), 0.0);
  EXPECT_EQ(a.ToString(), "0.0 / 0.0 / 0.0");
}

}  // namespace
}  // namespace proca
