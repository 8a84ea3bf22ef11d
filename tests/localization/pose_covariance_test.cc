// The pose covariance against Monte Carlo truth: with known pixel noise the
// true pose must fall inside the 1/2/3-sigma ellipsoids as often as a
// calibrated covariance says.
#include "localization/pose_covariance.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "localization/absolute_pose.h"

namespace proca {
namespace {

const Camera kDistortedCamera(CameraModel::kOpenCV, 1024, 768,
                     {868.99, 866.06, 525.94, 420.04, -0.399431, 0.188924, 0.000153, 0.000571});

struct Trial {
  Pose truth;
  std::vector<Correspondence2d3d> corr;
};

// `n` points 5-40 m in front of a camera at a random place, observed with
// Gaussian noise of `noise_px`.
Trial MakeTrial(std::uint32_t seed, int n, double noise_px) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  q.normalize();
  Trial t{Pose::FromCenter(q, Eigen::Vector3d(g(rng), g(rng), g(rng)) * 20), {}};
  while (static_cast<int>(t.corr.size()) < n) {
    const Eigen::Vector2d px(u(rng) * kDistortedCamera.width(), u(rng) * kDistortedCamera.height());
    const std::optional<Eigen::Vector3d> ray = kDistortedCamera.Unproject(px);
    if (!ray) continue;
    const Eigen::Vector3d world = t.truth.Inverse().Transform(*ray / ray->z() * (5 + 35 * u(rng)));
    t.corr.push_back({px + noise_px * Eigen::Vector2d(g(rng), g(rng)), world});
  }
  return t;
}

TEST(PoseCovarianceTest, TheTruePoseFallsInsideItsEllipsoidsAsOftenAsCalibrated) {
  std::vector<double> position, pose;
  double sigma_sum = 0;
  for (std::uint32_t trial = 0; trial < 300; ++trial) {
    const Trial t = MakeTrial(7000 + trial, 30, 1.0);
    AbsolutePoseOptions options;
    options.seed = trial;
    const AbsolutePoseResult r = EstimateAbsolutePose(kDistortedCamera, t.corr, options);
    ASSERT_TRUE(r.success) << trial;
    const std::optional<PoseCovariance> c = EstimatePoseCovariance(kDistortedCamera, t.corr, r.inliers, r.pose);
    ASSERT_TRUE(c.has_value()) << trial;
    sigma_sum += c->residual_sigma_px;
    const Eigen::Matrix<double, 6, 1> d = PoseDifference(r.pose, t.truth);
    position.push_back(*MahalanobisSquared(*c, d, true));
    pose.push_back(*MahalanobisSquared(*c, d, false));
  }
  const auto share = [](const std::vector<double>& chi2, double k) {
    return static_cast<double>(std::count_if(chi2.begin(), chi2.end(), [k](double x) { return x <= k * k; })) /
           static_cast<double>(chi2.size());
  };
  // The residual scale is estimated, not given: about the 1 px of noise.
  EXPECT_NEAR(sigma_sum / 300, 1.0, 0.1);
  // chi^2 with 3 and 6 degrees of freedom; 300 trials give about +-0.025.
  EXPECT_NEAR(share(position, 1), 0.199, 0.08);
  EXPECT_NEAR(share(position, 2), 0.739, 0.08);
  EXPECT_NEAR(share(position, 3), 0.971, 0.05);
  EXPECT_NEAR(share(pose, 2), 0.323, 0.08);
  EXPECT_NEAR(share(pose, 3), 0.826, 0.08);
}

TEST(PoseCovarianceTest, MorePointsAndLessNoiseGiveASmallerEllipsoid) {
  const Trial few = MakeTrial(1, 20, 2.0), many = MakeTrial(1, 400, 0.5);
  const AbsolutePoseResult a = EstimateAbsolutePose(kDistortedCamera, few.corr);
  const AbsolutePoseResult b = EstimateAbsolutePose(kDistortedCamera, many.corr);
  ASSERT_TRUE(a.success && b.success);
  const auto ca = EstimatePoseCovariance(kDistortedCamera, few.corr, a.inliers, a.pose);
  const auto cb = EstimatePoseCovariance(kDistortedCamera, many.corr, b.inliers, b.pose);
  ASSERT_TRUE(ca && cb);
  EXPECT_GT(ca->PositionStdM().norm(), 10 * cb->PositionStdM().norm());
  EXPECT_GT(ca->RotationStdDeg(), 10 * cb->RotationStdDeg());
  EXPECT_GT(cb->RotationStdDeg(), 0);
}

TEST(PoseCovarianceTest, TooFewInliersGiveNone) {
  const Trial t = MakeTrial(3, 10, 1.0);
  EXPECT_FALSE(EstimatePoseCovariance(kDistortedCamera, t.corr, {0, 1, 2}, t.truth).has_value());
  EXPECT_TRUE(EstimatePoseCovariance(kDistortedCamera, t.corr, {0, 1, 2, 3, 4}, t.truth).has_value());
}

TEST(PoseCovarianceTest, DifferenceIsTheLeftRotationAndTheCentreOffset) {
  const Pose estimate = Pose::FromCenter(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 2, 3));
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()));
  const Pose truth = Pose::FromCenter(turn, Eigen::Vector3d(1.5, 2, 3));
  const Eigen::Matrix<double, 6, 1> d = PoseDifference(estimate, truth);
  EXPECT_NEAR(d[2], 0.1, 1e-12);
  EXPECT_NEAR(d.head<2>().norm(), 0, 1e-12);
  EXPECT_NEAR(d[3], 0.5, 1e-12);
  EXPECT_NEAR(d.tail<2>().norm(), 0, 1e-12);
  EXPECT_NEAR(PoseDifference(truth, truth).norm(), 0, 1e-12);
}

}  // namespace
}  // namespace proca
