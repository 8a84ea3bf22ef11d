// GP3P + rig refinement on a synthetic two-camera rig with known truth: the
// rig finds its pose where each camera alone has too few inliers.
#include "localization/rig_absolute_pose.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "geometry/pose_error.h"

namespace proca {
namespace {

const Camera kRigCamera(CameraModel::kPinhole, 1024, 768, {868.99, 866.06, 525.94, 420.04});

// Two cameras looking to opposite sides of the vehicle, 0.7 m apart (as
// CMU-Seasons' c0 and c1).
std::vector<RigCamera> SideLookingRig() {
  const Eigen::Quaterniond left(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  const Eigen::Quaterniond right(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()));
  return {{kRigCamera, Pose::FromCenter(left, Eigen::Vector3d(0, 0, 0))},
          {kRigCamera, Pose::FromCenter(right, Eigen::Vector3d(0.7, 0, 0))}};
}

struct RigScene {
  Pose truth;  // rig from world
  std::vector<RigCorrespondence> corr;
  std::vector<std::vector<Correspondence2d3d>> per_camera;
};

// `inliers` points 5-30 m in front of each camera, observed with noise, and
// `outliers` random pixels per camera.
RigScene MakeRigScene(std::uint32_t seed, const std::vector<RigCamera>& rig, int inliers, int outliers) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> noise(0, 0.5);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  RigScene s{Pose::FromCenter(q, Eigen::Vector3d(n(rng), n(rng), n(rng)) * 20), {}, {}};
  s.per_camera.resize(rig.size());
  for (int c = 0; c < static_cast<int>(rig.size()); ++c) {
    const Pose cam = rig[c].cam_from_rig * s.truth;
    for (int k = 0; k < inliers + outliers; ++k) {
      const Eigen::Vector2d px(u(rng) * kRigCamera.width(), u(rng) * kRigCamera.height());
      const Eigen::Vector3d ray = *kRigCamera.Unproject(px);
      const Eigen::Vector3d world = cam.Inverse().Transform(ray / ray.z() * (5 + 25 * u(rng)));
      const Eigen::Vector2d obs =
          k < inliers ? Eigen::Vector2d(px + Eigen::Vector2d(noise(rng), noise(rng)))
                      : Eigen::Vector2d(u(rng) * kRigCamera.width(), u(rng) * kRigCamera.height());
      s.corr.push_back({c, {obs, world}});
      s.per_camera[c].push_back({obs, world});
    }
  }
  return s;
}

TEST(RigAbsolutePoseTest, TheRigLocalizesWhereEachCameraAloneHasTooFewInliers) {
  const std::vector<RigCamera> rig = SideLookingRig();
  AbsolutePoseOptions options;  // 12 inliers needed
  int rig_good = 0, single_good = 0;
  for (std::uint32_t trial = 0; trial < 20; ++trial) {
    const RigScene s = MakeRigScene(trial, rig, 8, 5);
    options.seed = trial + 1;
    for (int c = 0; c < 2; ++c) single_good += EstimateAbsolutePose(kRigCamera, s.per_camera[c], options).success;
    const RigPoseResult r = EstimateRigPose(rig, s.corr, options);
    if (!r.success) continue;
    const PoseError e = ComputePoseError(r.pose, s.truth);
    EXPECT_LT(e.position_m, 0.1) << trial;
    EXPECT_LT(e.rotation_deg, 0.2) << trial;
    // Both cameras contribute, and each camera's pose follows from the rig's.
    EXPECT_GE(r.inliers_per_camera[0], 6) << trial;
    EXPECT_GE(r.inliers_per_camera[1], 6) << trial;
    const PoseError e1 = ComputePoseError(r.CameraPose(rig, 1), rig[1].cam_from_rig * s.truth);
    EXPECT_LT(e1.position_m, 0.1) << trial;
    rig_good += e.position_m < 0.1 && e.rotation_deg < 0.2;
  }
  EXPECT_EQ(single_good, 0);
  EXPECT_GE(rig_good, 19);
}

TEST(RigAbsolutePoseTest, ManyInliersGiveAnAccuratePose) {
  const std::vector<RigCamera> rig = SideLookingRig();
  const RigScene s = MakeRigScene(7, rig, 100, 100);  // half outliers
  const RigPoseResult r = EstimateRigPose(rig, s.corr);
  ASSERT_TRUE(r.success) << r.failure;
  const PoseError e = ComputePoseError(r.pose, s.truth);
  EXPECT_LT(e.position_m, 0.02);
  EXPECT_LT(e.rotation_deg, 0.05);
  EXPECT_GE(static_cast<int>(r.inliers.size()), 190);
  EXPECT_LE(static_cast<int>(r.inliers.size()), 205);
  EXPECT_LT(r.mean_inlier_error_px, 1.5);
}

TEST(RigAbsolutePoseTest, DegenerateInputFailsWithAReason) {
  const std::vector<RigCamera> rig = SideLookingRig();
  EXPECT_EQ(EstimateRigPose({}, {}).failure, "a rig without cameras");
  RigScene s = MakeRigScene(3, rig, 1, 0);
  EXPECT_EQ(EstimateRigPose(rig, s.corr).failure, "fewer than 4 usable correspondences (2)");
  // Correspondences of a camera the rig does not have are not used.
  s.corr.push_back({5, s.corr.front().observation});
  s.corr.push_back({-1, s.corr.front().observation});
  EXPECT_EQ(EstimateRigPose(rig, s.corr).failure, "fewer than 4 usable correspondences (2)");
  const RigPoseResult pure_noise = EstimateRigPose(rig, MakeRigScene(4, rig, 0, 40).corr);
  EXPECT_FALSE(pure_noise.success);
  EXPECT_TRUE(pure_noise.pose.Translation().allFinite());
}

}  // namespace
}  // namespace proca
