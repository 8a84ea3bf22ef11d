#include "localization/sequence_prior.h"

#include <gtest/gtest.h>

namespace proca {
namespace {

Pose At(double x, double y, double yaw_deg = 0) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY()));
  return Pose::FromCenter(q, Eigen::Vector3d(x, y, 0));
}

TEST(SequencePriorTest, NothingToSayWithoutARecentFix) {
  SequencePrior prior;
  EXPECT_FALSE(prior.Predict(0).has_value());
  prior.AddFix("a", "c0", 0, At(0, 0));
  EXPECT_FALSE(prior.Predict(10.5).has_value());           // past max_gap_s
  EXPECT_FALSE(prior.PredictPose("c1", 0.5).has_value());  // no fix of that camera
}

TEST(SequencePriorTest, OneFixGivesAWideCircleAroundIt) {
  SequencePrior prior;
  prior.AddFix("a", "c0", 2, At(3, 4));
  const auto p = prior.Predict(2.5);
  ASSERT_TRUE(p.has_value());
  EXPECT_FALSE(p->constant_velocity);
  EXPECT_NEAR((p->centre - Eigen::Vector3d(3, 4, 0)).norm(), 0, 1e-9);
  EXPECT_DOUBLE_EQ(p->radius_m, 10 + 20 * 0.5);
  EXPECT_EQ(p->last_fix, "a");
}

TEST(SequencePriorTest, TwoFixesExtrapolateAtConstantVelocity) {
  SequencePrior prior;
  prior.AddFix("a", "c0", 0, At(0, 0));
  prior.AddFix("b", "c0", 1, At(10, 0));
  const auto p = prior.Predict(1.5);
  ASSERT_TRUE(p.has_value());
  EXPECT_TRUE(p->constant_velocity);
  EXPECT_NEAR((p->centre - Eigen::Vector3d(15, 0, 0)).norm(), 0, 1e-9);
  EXPECT_DOUBLE_EQ(p->radius_m, 10 + 5 * 0.5);
}

TEST(SequencePriorTest, IsCausal) {
  SequencePrior prior;
  prior.AddFix("a", "c0", 0, At(0, 0));
  prior.AddFix("b", "c0", 1, At(10, 0));
  prior.AddFix("later", "c0", 3, At(100, 0));  // after the time asked about: ignored
  const auto p = prior.Predict(1.5);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->last_fix, "b");
  EXPECT_NEAR(p->centre.x(), 15, 1e-9);
}

TEST(SequencePriorTest, FixesMayArriveOutOfOrder) {
  SequencePrior prior;
  prior.AddFix("b", "c0", 1, At(10, 0));
  prior.AddFix("old", "c0", -100, At(-999, 0));  // far outside the gap
  prior.AddFix("a", "c0", 0, At(0, 0));
  const auto p = prior.Predict(1.5);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->last_fix, "b");
  EXPECT_NEAR((p->centre - Eigen::Vector3d(15, 0, 0)).norm(), 0, 1e-9);
}

TEST(SequencePriorTest, VelocityWithinOneCameraIgnoresTheRigBaseline) {
  // c1 sits 0.7 m to the side of c0 at every frame; mixing the two cameras
  // would bend the velocity sideways.
  SequencePrior prior;
  prior.AddFix("a0", "c0", 0, At(0, 0));
  prior.AddFix("a1", "c1", 0.4, At(4, 0.7));
  prior.AddFix("b0", "c0", 1, At(10, 0));
  const auto p = prior.Predict(2);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR((p->centre - Eigen::Vector3d(20, 0, 0)).norm(), 0, 1e-9);
}

TEST(SequencePriorTest, PredictedPoseKeepsTheCamerasRotation) {
  SequencePrior prior;
  prior.AddFix("a0", "c0", 0, At(0, 0, 90));
  prior.AddFix("b0", "c0", 1, At(10, 0, 90));
  prior.AddFix("b1", "c1", 1, At(10, 0.7, -90));
  const auto pose = prior.PredictPose("c1", 2);
  ASSERT_TRUE(pose.has_value());
  EXPECT_NEAR((pose->Center() - Eigen::Vector3d(20, 0.7, 0)).norm(), 0, 1e-9);
  EXPECT_NEAR(pose->Quaternion().angularDistance(At(0, 0, -90).Quaternion()), 0, 1e-9);
}

TEST(SequencePriorTest, WhichPosesStandBesideThePrior) {
  const SequencePriorOptions options;  // weak poses: 6 inliers, 10 degrees
  PositionPrior prior;
  prior.centre = Eigen::Vector3d(0, 0, 0);
  prior.radius_m = 10;
  const Pose predicted = At(0, 0, 30);
  const int min_inliers = 12;
  // Strong evidence outweighs the prior, wherever it puts the camera on
  // the map, but not off it (a far, degenerate pose).
  EXPECT_TRUE(PoseAgreesWithPrior(prior, predicted, At(500, 0), 24, min_inliers, true, options));
  EXPECT_FALSE(PoseAgreesWithPrior(prior, predicted, At(500, 0), 24, min_inliers, false, options));
  // A usual pose must lie in the circle.
  EXPECT_FALSE(PoseAgreesWithPrior(prior, predicted, At(50, 0), 12, min_inliers, true, options));
  EXPECT_TRUE(PoseAgreesWithPrior(prior, predicted, At(5, 5, 90), 12, min_inliers, true, options));
  // A weak one also turned like the motion's pose.
  EXPECT_TRUE(PoseAgreesWithPrior(prior, predicted, At(3, 0, 36), 7, min_inliers, true, options));
  EXPECT_FALSE(PoseAgreesWithPrior(prior, predicted, At(3, 0, 50), 7, min_inliers, true, options));
  EXPECT_FALSE(PoseAgreesWithPrior(prior, std::nullopt, At(3, 0, 30), 7, min_inliers, true, options));
  EXPECT_FALSE(PoseAgreesWithPrior(prior, predicted, At(3, 0, 30), 5, min_inliers, true, options));
}

}  // namespace
}  // namespace proca
