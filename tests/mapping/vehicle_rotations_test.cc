#include "mapping/vehicle_rotations.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace proca {
namespace {

constexpr double kDeg = M_PI / 180;

// Vehicle-to-camera of a level camera looking `yaw` to the left of the
// travel and `pitch` down (camera: x right, y down, z forward).
Eigen::Matrix3d Mount(double yaw, double pitch) {
  const Eigen::Vector3d z(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), -std::sin(pitch));
  const Eigen::Vector3d x(std::sin(yaw), -std::cos(yaw), 0);
  Eigen::Matrix3d camera_to_vehicle;
  camera_to_vehicle << x, z.cross(x), z;
  return camera_to_vehicle.transpose();
}

Eigen::Matrix3d VehicleFrame(double heading) {
  const Eigen::Vector3d h(std::cos(heading), std::sin(heading), 0), up(0, 0, 1);
  Eigen::Matrix3d v;
  v << h, up.cross(h), up;
  return v;
}

double AngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a * b.transpose()).angle() / kDeg;
}

// Two cameras 45 degrees left and right of the travel, 4 degrees down, on a
// vehicle driving 60 m straight and then through a 40-degree bend, one frame
// per metre. The GPS heading given per image is 3 degrees noisy; the pairs
// (each camera's images up to 5 apart) carry 0.1 degrees of noise, and ten
// pairs between the two cameras are wrong matches, turned 90 degrees or more.
struct Drive {
  std::vector<SequenceImage> images;
  std::vector<PairRotation> pairs;
  std::map<std::uint32_t, Eigen::Matrix3d> truth, mounts;
};

Drive MakeDrive() {
  Drive d;
  d.mounts = {{1, Mount(45 * kDeg, 4 * kDeg)}, {2, Mount(-45 * kDeg, 4 * kDeg)}};
  std::mt19937 rng(11);
  std::normal_distribution<double> heading_noise(0, 3 * kDeg), pair_noise(0, 0.1 * kDeg);
  const int n = 100;
  std::vector<Eigen::Vector3d> centre(n);
  std::vector<double> heading(n);
  Eigen::Vector3d at(0, 0, 0);
  for (int i = 0; i < n; ++i) {
    heading[i] = i < 60 ? 0.0 : (i - 60) * 1.0 * kDeg;
    centre[i] = at;
    at += Eigen::Vector3d(std::cos(heading[i]), std::sin(heading[i]), 0);
  }
  for (const auto& [cam, mount] : d.mounts) {
    for (int i = 0; i < n; ++i) {
      const std::uint32_t id = cam * 1000 + static_cast<std::uint32_t>(i);
      d.truth[id] = mount * VehicleFrame(heading[i]).transpose();
      d.images.push_back({id, cam, i, VehicleFrame(heading[i] + heading_noise(rng))});
    }
    for (int i = 0; i < n; ++i) {
      for (int gap = 1; gap <= 5 && i + gap < n; ++gap) {
        const std::uint32_t a = cam * 1000 + static_cast<std::uint32_t>(i), b = a + static_cast<std::uint32_t>(gap);
        const Eigen::Vector3d noise(pair_noise(rng), pair_noise(rng), pair_noise(rng));
        const Eigen::Matrix3d r =
            Eigen::AngleAxisd(noise.norm(), noise.normalized()).toRotationMatrix() * d.truth[b] * d.truth[a].transpose();
        const Eigen::Vector3d t = (d.truth[b] * (centre[i] - centre[i + gap])).normalized();
        d.pairs.push_back({a, b, {r, t, 50}});
      }
    }
  }
  for (int k = 0; k < 10; ++k) {
    const Eigen::Matrix3d wrong = Eigen::AngleAxisd((90 + 8 * k) * kDeg, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
    d.pairs.push_back({1000u + static_cast<std::uint32_t>(5 * k), 2000u + static_cast<std::uint32_t>(5 * k + 2),
                       {wrong, Eigen::Vector3d::UnitX(), 40}});
  }
  return d;
}

TEST(VehicleRotationsTest, MountsFromTheTravelAndRotationsThroughTheBend) {
  const Drive d = MakeDrive();
  VehicleRotationReport report;
  const std::map<std::uint32_t, Eigen::Matrix3d> r = VehicleRotations(d.images, d.pairs, {}, &report);
  ASSERT_EQ(r.size(), d.truth.size());
  for (const auto& [cam, mount] : d.mounts) {
    ASSERT_TRUE(report.mounts.count(cam));
    EXPECT_LT(AngleDeg(report.mounts.at(cam), mount), 1.0) << "camera " << cam;
    EXPECT_EQ(report.travel_pairs.at(cam), 5 * 100 - 15);
  }
  EXPECT_EQ(report.pairs_left_out, 10);  // the wrong matches, not one good pair
  std::vector<double> err, heading_only;
  for (const auto& [id, rot] : r) err.push_back(AngleDeg(rot, d.truth.at(id)));
  for (const SequenceImage& im : d.images) {
    heading_only.push_back(AngleDeg(d.mounts.at(im.camera) * im.vehicle.transpose(), d.truth.at(im.id)));
  }
  std::sort(err.begin(), err.end());
  std::sort(heading_only.begin(), heading_only.end());
  std::cout << "rotations off by median " << err[err.size() / 2] << " deg, max " << err.back()
            << "; mount and GPS heading alone: median " << heading_only[heading_only.size() / 2] << ", max "
            << heading_only.back() << " deg\n";
  // The pairs average most of the GPS heading's noise away.
  EXPECT_LT(err[err.size() / 2], 1.0);
  EXPECT_LT(err.back(), 2.0);
  EXPECT_GT(heading_only[heading_only.size() / 2], 1.5);
  EXPECT_GT(heading_only.back(), 6.0);
}

TEST(VehicleRotationsTest, ACameraWithoutTravelPairsIsLeftOut) {
  Drive d = MakeDrive();
  d.pairs.erase(std::remove_if(d.pairs.begin(), d.pairs.end(), [](const PairRotation& p) { return p.a / 1000 == 2; }),
                d.pairs.end());
  VehicleRotationReport report;
  const std::map<std::uint32_t, Eigen::Matrix3d> r = VehicleRotations(d.images, d.pairs, {}, &report);
  EXPECT_EQ(report.mounts.count(2), 0u);
  EXPECT_EQ(r.size(), 100u);
  for (const auto& [id, rot] : r) EXPECT_EQ(id / 1000, 1u);
}

}  // namespace
}  // namespace proca
