#include "mapping/two_view_geometry.h"

#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace proca {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Points 4-20 m in front of camera 1, seen by camera 2 at x_2 = R x_1 + t.
struct PairScene {
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  std::vector<Eigen::Vector2d> x1, x2;
};

PairScene MakeScene(const Eigen::Matrix3d& r, const Eigen::Vector3d& t, int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> lateral(-4, 4), depth(4, 20);
  PairScene s{r, t, {}, {}};
  while (static_cast<int>(s.x1.size()) < n) {
    const Eigen::Vector3d p(lateral(rng), lateral(rng), depth(rng));
    const Eigen::Vector3d q = r * p + t;
    if (q.z() < 0.5) continue;
    s.x1.push_back(p.hnormalized());
    s.x2.push_back(q.hnormalized());
  }
  return s;
}

TEST(RelativePoseFromEssentialTest, RecoversRotationAndTravelDirection) {
  // A car camera stepping forward-sideways 1 m while turning 3 degrees.
  const Eigen::Matrix3d r = Eigen::AngleAxisd(3 * M_PI / 180, Eigen::Vector3d(0.05, 1, 0).normalized()).toRotationMatrix();
  const Eigen::Vector3d c2(0.7, 0.0, 0.7);  // camera 2's centre in camera 1's frame
  const Eigen::Vector3d t = -r * c2;
  const PairScene s = MakeScene(r, t, 60, 1);
  // E is known up to scale and sign only.
  for (double scale : {1.0, -2.5}) {
    const std::optional<RelativePose> rel = RelativePoseFromEssential(scale * Skew(t) * r, s.x1, s.x2);
    ASSERT_TRUE(rel.has_value());
    EXPECT_LT(Eigen::AngleAxisd(rel->rotation * r.transpose()).angle(), 1e-9);
    EXPECT_LT((rel->translation - t.normalized()).norm(), 1e-9);
    EXPECT_EQ(rel->in_front, 60);
  }
}

TEST(RelativePoseFromEssentialTest, RefusesMissingOrMismatchedInput) {
  const Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d t(1, 0, 0);
  const PairScene s = MakeScene(r, t, 20, 2);
  EXPECT_FALSE(RelativePoseFromEssential(Eigen::Matrix3d::Zero(), s.x1, s.x2).has_value());
  EXPECT_FALSE(RelativePoseFromEssential(Skew(t) * r, {}, {}).has_value());
  EXPECT_FALSE(RelativePoseFromEssential(Skew(t) * r, s.x1, {s.x2.begin(), s.x2.begin() + 3}).has_value());
}

}  // namespace
}  // namespace proca
