// OpenGV RANSAC + Ceres refinement on synthetic correspondences with known
// truth, and every degenerate case the localizer must survive.
#include "localization/absolute_pose.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "geometry/camera_projection.h"
#include "geometry/pose_error.h"
#include "localization/pose_refinement.h"

namespace proca {
namespace {

struct Scene {
  Camera camera;
  Pose truth;
  std::vector<Correspondence2d3d> corr;
  std::vector<bool> outlier;
};

Pose RandomPose(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return Pose::FromCenter(q, Eigen::Vector3d(n(rng), n(rng), n(rng)) * 20);
}

// Points 5-30 m in front of the camera, seen in the image; a share of the
// correspondences replaced by random pixels.
Scene MakeScene(std::uint32_t seed, const Camera& camera, int n, double noise_px, double outlier_share) {
  std::mt19937 rng(seed);
  Scene s{camera, RandomPose(rng), {}, {}};
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> noise(0, noise_px);
  while (static_cast<int>(s.corr.size()) < n) {
    const Eigen::Vector2d px(u(rng) * camera.width(), u(rng) * camera.height());
    const std::optional<Eigen::Vector3d> ray = camera.Unproject(px);
    if (!ray) continue;
    const double depth = 5 + 25 * u(rng);
    const Eigen::Vector3d x_cam = *ray / ray->z() * depth;
    const Eigen::Vector3d world = s.truth.Inverse().Transform(x_cam);
    const bool out = u(rng) < outlier_share;
    Eigen::Vector2d obs = out ? Eigen::Vector2d(u(rng) * camera.width(), u(rng) * camera.height())
                              : px + Eigen::Vector2d(noise(rng), noise(rng));
    s.corr.push_back({obs, world});
    s.outlier.push_back(out);
  }
  return s;
}

const Camera kPinhole(CameraModel::kPinhole, 1024, 768, {868.99, 866.06, 525.94, 420.04});
const Camera kOpenCv(CameraModel::kOpenCV, 1024, 768,
                     {868.99, 866.06, 525.94, 420.04, -0.399431, 0.188924, 0.000153, 0.000571});

TEST(AbsolutePoseTest, RecoversThePoseFromHalfOutliersInNinetyNineOfAHundredTrials) {
  int good = 0;
  double worst_rot = 0, worst_pos = 0;
  for (std::uint32_t trial = 0; trial < 100; ++trial) {
    const Scene s = MakeScene(1000 + trial, trial % 2 ? kOpenCv : kPinhole, 500, 1.0, 0.5);
    AbsolutePoseOptions o;
    o.seed = trial;
    const AbsolutePoseResult r = EstimateAbsolutePose(s.camera, s.corr, o);
    if (!r.success) continue;
    const PoseError e = ComputePoseError(r.pose, s.truth);
    worst_rot = std::max(worst_rot, e.rotation_deg);
    worst_pos = std::max(worst_pos, e.position_m);
    if (e.rotation_deg < 0.1 && e.position_m < 0.01) ++good;
  }
  std::cout << good << " of 100 within 0.1 deg and 0.01 m (worst " << worst_rot << " deg, " << worst_pos
            << " m)\n";
  EXPECT_GE(good, 99);
}

TEST(AbsolutePoseTest, InliersAreTheTrueInliers) {
  const Scene s = MakeScene(7, kOpenCv, 500, 1.0, 0.5);
  const AbsolutePoseResult r = EstimateAbsolutePose(s.camera, s.corr);
  ASSERT_TRUE(r.success) << r.failure;
  int wrong = 0;
  for (int i : r.inliers) wrong += s.outlier[static_cast<std::size_t>(i)] ? 1 : 0;
  // A random pixel lands within 8 px of the true projection now and then.
  EXPECT_LE(wrong, 5);
  EXPECT_GE(r.inliers.size(), 230u);
  EXPECT_LT(r.mean_inlier_error_px, 2.0);
}

// Good matches: the tight pass's pose wins, every inlier within its
// threshold. Matches too noisy for it: the loose pass still places the
// query (and the tight one alone would not).
TEST(AbsolutePoseTest, TheTightPassWinsOnGoodMatchesAndTheLooseOnePlacesNoisyOnes) {
  const Scene good = MakeScene(21, kPinhole, 400, 1.0, 0.5);
  const AbsolutePoseResult r = EstimateAbsolutePose(good.camera, good.corr);
  ASSERT_TRUE(r.success) << r.failure;
  for (int i : r.inliers) {
    EXPECT_LE(*ReprojectionErrorPx(good.camera, r.pose, good.corr[static_cast<std::size_t>(i)]), 4.0) << i;
  }
  EXPECT_GE(r.inliers.size(), 180u);

  // 40 matches, about 40 % within 4 px of the truth and 86 % within 8.
  const Scene noisy = MakeScene(22, kPinhole, 40, 4.0, 0.0);
  AbsolutePoseOptions both;
  both.min_inliers = 30;
  AbsolutePoseOptions tight_only = both;
  tight_only.max_error_px = 4.0;
  tight_only.tight_error_px = 0;
  EXPECT_FALSE(EstimateAbsolutePose(noisy.camera, noisy.corr, tight_only).success);
  const AbsolutePoseResult loose = EstimateAbsolutePose(noisy.camera, noisy.corr, both);
  ASSERT_TRUE(loose.success) << loose.failure;
  EXPECT_GE(loose.inliers.size(), 30u);
  EXPECT_LT(ComputePoseError(loose.pose, noisy.truth).position_m, 0.5);
}

TEST(AbsolutePoseTest, SameSeedSameResult) {
  const Scene s = MakeScene(11, kPinhole, 300, 1.0, 0.6);
  AbsolutePoseOptions o;
  o.seed = 42;
  o.refine = false;  // the RANSAC pose itself must repeat
  const AbsolutePoseResult a = EstimateAbsolutePose(s.camera, s.corr, o);
  const AbsolutePoseResult b = EstimateAbsolutePose(s.camera, s.corr, o);
  ASSERT_TRUE(a.success);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.pose.Quaternion().coeffs(), b.pose.Quaternion().coeffs());
  EXPECT_EQ(a.pose.Translation(), b.pose.Translation());
}

TEST(AbsolutePoseTest, FewerThanFourCorrespondencesFail) {
  const Scene s = MakeScene(3, kPinhole, 3, 0.0, 0.0);
  const AbsolutePoseResult r = EstimateAbsolutePose(s.camera, s.corr);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.failure.find("fewer than 4"), std::string::npos) << r.failure;
  EXPECT_FALSE(EstimateAbsolutePose(kPinhole, {}).success);
}

TEST(AbsolutePoseTest, CollinearPointsFailWithoutANonFinitePose) {
  std::vector<Correspondence2d3d> corr;
  const Pose truth;
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d p(0.1 * i, 0.05 * i, 10 + 0.2 * i);  // one line
    corr.push_back({*kPinhole.Project(truth.Transform(p)), p});
  }
  const AbsolutePoseResult r = EstimateAbsolutePose(kPinhole, corr);
  EXPECT_TRUE(r.pose.Quaternion().coeffs().allFinite());
  EXPECT_TRUE(r.pose.Translation().allFinite());
  if (r.success) {
    // A line of points fixes no pose; whatever came out must still explain them.
    EXPECT_LT(r.mean_inlier_error_px, 8.0);
  } else {
    EXPECT_FALSE(r.failure.empty());
  }
}

TEST(AbsolutePoseTest, PointsBehindTheCameraFail) {
  // Every 3D point mirrored behind the true camera: the pixels still lie on
  // the lines through the points, but a mirror is no rigid motion, so no pose
  // sees the points in front at those pixels.
  const Scene s = MakeScene(5, kPinhole, 100, 0.0, 0.0);
  std::vector<Correspondence2d3d> corr;
  for (const Correspondence2d3d& c : s.corr) {
    const Eigen::Vector3d cam = s.truth.Transform(c.point);
    corr.push_back({c.pixel, s.truth.Inverse().Transform(Eigen::Vector3d(cam.x(), cam.y(), -cam.z()))});
  }
  const AbsolutePoseResult r = EstimateAbsolutePose(kPinhole, corr);
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(r.pose.Translation().allFinite());
}

TEST(AbsolutePoseTest, AllOutliersFail) {
  const Scene s = MakeScene(9, kPinhole, 400, 1.0, 1.0);
  const AbsolutePoseResult r = EstimateAbsolutePose(s.camera, s.corr);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.failure.find("inliers"), std::string::npos) << r.failure;
  EXPECT_TRUE(r.inliers.empty());
}

TEST(AbsolutePoseTest, NonFiniteInputIsSkipped) {
  Scene s = MakeScene(13, kPinhole, 200, 0.5, 0.2);
  s.corr[0].point.x() = std::nan("");
  s.corr[1].pixel.y() = std::numeric_limits<double>::infinity();
  const AbsolutePoseResult r = EstimateAbsolutePose(s.camera, s.corr);
  ASSERT_TRUE(r.success) << r.failure;
  EXPECT_LT(ComputePoseError(r.pose, s.truth).position_m, 0.05);
}

TEST(CameraProjectionTest, TemplateProjectionEqualsTheCameraModel) {
  const std::vector<Camera> cameras = {
      kPinhole, kOpenCv, Camera(CameraModel::kSimpleRadial, 640, 480, {500, 320, 240, -0.1}),
      Camera(CameraModel::kRadial, 640, 480, {500, 320, 240, -0.1, 0.02}),
      Camera(CameraModel::kSimplePinhole, 640, 480, {500, 320, 240})};
  for (const Camera& c : cameras) {
    const CameraIntrinsics in = CameraIntrinsics::Of(c);
    for (double x : {-0.5, -0.1, 0.0, 0.3}) {
      for (double y : {-0.4, 0.0, 0.2}) {
        double u, v;
        NormalizedToPixel(in, x, y, &u, &v);
        const Eigen::Vector2d expected = c.NormalizedToImage({x, y});
        EXPECT_NEAR(u, expected.x(), 1e-9) << CameraModelName(c.model());
        EXPECT_NEAR(v, expected.y(), 1e-9) << CameraModelName(c.model());
      }
    }
  }
}

}  // namespace
}  // namespace proca
