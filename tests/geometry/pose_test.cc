#include "geometry/pose.h"

#include <random>

#include <gtest/gtest.h>
#include <opengv/absolute_pose/CentralAbsoluteAdapter.hpp>
#include <opengv/absolute_pose/methods.hpp>

namespace proca {
namespace {

Pose RandomPose(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  const Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return Pose(q, Eigen::Vector3d(n(rng), n(rng), n(rng)) * 10);
}

void ExpectSamePose(const Pose& a, const Pose& b, double tol) {
  EXPECT_LT((a.Rotation() - b.Rotation()).norm(), tol);
  EXPECT_LT((a.Translation() - b.Translation()).norm(), tol);
}

TEST(PoseTest, IdentityByDefault) {
  const Pose p;
  EXPECT_EQ(p.Rotation(), Eigen::Matrix3d::Identity());
  EXPECT_EQ(p.Translation(), Eigen::Vector3d::Zero());
  EXPECT_EQ(p.Center(), Eigen::Vector3d::Zero());
}

TEST(PoseTest, QuaternionIsWxyzHamilton) {
  // 90 degrees about z, w x y z = (cos 45, 0, 0, sin 45): maps x to y.
  const double s = std::sqrt(0.5);
  const Pose p(Eigen::Quaterniond(s, 0, 0, s), Eigen::Vector3d::Zero());
  EXPECT_LT((p.Transform({1, 0, 0}) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-15);
}

TEST(PoseTest, NormalisesAndFixesTheQuaternionSign) {
  const Pose p(Eigen::Quaterniond(-2, 0, 0, 0), Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(p.Quaternion().w(), 1.0);
  EXPECT_DOUBLE_EQ(p.Quaternion().norm(), 1.0);
}

// A pose's quaternion, read back (a pose file, a localize log), is the same
// to the last bit: it is not normalised a second time.
TEST(PoseTest, AQuaternionReadBackIsKeptBitForBit) {
  std::mt19937 rng(3);
  int changed = 0;
  for (int i = 0; i < 20000; ++i) {
    const Pose p = RandomPose(rng);
    const Pose again(p.Quaternion(), p.Translation());
    changed += again.Quaternion().coeffs() != p.Quaternion().coeffs();
  }
  EXPECT_EQ(changed, 0);  // 4e-16 as the bound: 1.6 % changed
}

TEST(PoseTest, CenterAndTranslationRoundTrip) {
  std::mt19937 rng(1);
  for (int i = 0; i < 100; ++i) {
    const Pose p = RandomPose(rng);
    const Eigen::Vector3d c = p.Center();
    // The centre maps to the camera origin.
    EXPECT_LT(p.Transform(c).norm(), 1e-12);
    EXPECT_LT((c + p.Rotation().transpose() * p.Translation()).norm(), 1e-12);
    ExpectSamePose(Pose::FromCenter(p.Quaternion(), c), p, 1e-12);
  }
}

TEST(PoseTest, ComposeAndInvert) {
  std::mt19937 rng(2);
  for (int i = 0; i < 100; ++i) {
    const Pose a = RandomPose(rng), b = RandomPose(rng);
    const Eigen::Vector3d x(1.5, -2, 7);
    EXPECT_LT(((a * b).Transform(x) - a.Transform(b.Transform(x))).norm(), 1e-10);
    ExpectSamePose(a * a.Inverse(), Pose(), 1e-12);
    ExpectSamePose(a.Inverse() * a, Pose(), 1e-12);
    EXPECT_LT((a.Inverse().Transform(a.Transform(x)) - x).norm(), 1e-10);
    EXPECT_LT((a.Inverse().Translation() - a.Center()).norm(), 1e-10);
  }
}

TEST(PoseTest, CameraToWorldConversionRoundTrips) {
  std::mt19937 rng(3);
  for (int i = 0; i < 100; ++i) {
    const Pose p = RandomPose(rng);
    const Eigen::Matrix<double, 3, 4> cw = p.ToCameraToWorld();
    EXPECT_LT((cw.col(3) - p.Center()).norm(), 1e-12);
    EXPECT_LT((cw.leftCols<3>() - p.Rotation().transpose()).norm(), 1e-12);
    ExpectSamePose(Pose::FromCameraToWorld(cw), p, 1e-12);
  }
}

// The real OpenGV solver, fed bearing vectors made with our convention, must
// return our pose once converted: this pins the convention end to end.
TEST(PoseTest, OpenGvSolverResultConvertsToOurPose) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1, 1), depth(5, 30);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose truth = RandomPose(rng);
    opengv::bearingVectors_t bearings;
    opengv::points_t points;
    while (points.size() < 30) {
      const Eigen::Vector3d x_cam = Eigen::Vector3d(u(rng), u(rng), 1.0) * depth(rng);
      points.push_back(truth.Inverse().Transform(x_cam));
      bearings.push_back(x_cam.normalized());
    }
    opengv::absolute_pose::CentralAbsoluteAdapter adapter(bearings, points);
    const opengv::transformation_t cam_to_world = opengv::absolute_pose::epnp(adapter);
    const Pose estimate = Pose::FromCameraToWorld(cam_to_world);
    EXPECT_LT((estimate.Rotation() - truth.Rotation()).norm(), 1e-6);
    EXPECT_LT((estimate.Center() - truth.Center()).norm(), 1e-6);
  }
}

}  // namespace
}  // namespace proca
