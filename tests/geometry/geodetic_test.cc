#include "geometry/geodetic.h"

#include <gtest/gtest.h>

#include "core/input_error.h"

namespace proca {
namespace {

TEST(LocalEnuFrameTest, OriginIsZeroAndAxesPointEastNorthUp) {
  const LocalEnuFrame frame({40.4406, -79.9959, 230});
  EXPECT_LT(frame.ToEnu({40.4406, -79.9959, 230}).norm(), 1e-9);
  // 0.001 degree of latitude is about 111 m north; of longitude, 111 cos(lat) m east.
  const Eigen::Vector3d north = frame.ToEnu({40.4416, -79.9959, 230});
  EXPECT_NEAR(north.y(), 111.0, 0.2);
  EXPECT_NEAR(north.x(), 0.0, 1e-6);
  const Eigen::Vector3d east = frame.ToEnu({40.4406, -79.9949, 230});
  EXPECT_NEAR(east.x(), 84.7, 0.3);
  EXPECT_GT(frame.ToEnu({40.4406, -79.9959, 240}).z(), 9.99);
}

TEST(LocalEnuFrameTest, RoundTrip) {
  const LocalEnuFrame frame({40.4406, -79.9959, 230});
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(10, -20, 3), Eigen::Vector3d(-1500, 800, -2)}) {
    const GeodeticPoint g = frame.ToGeodetic(p);
    EXPECT_LT((frame.ToEnu(g) - p).norm(), 1e-6);
  }
}

// A camera from its axes in ENU (right, down, forward as the rotation's rows).
Pose CameraAt(const Eigen::Vector3d& centre, const Eigen::Vector3d& right, const Eigen::Vector3d& forward) {
  Eigen::Matrix3d r;
  r.row(0) = right.normalized();
  r.row(2) = forward.normalized();
  r.row(1) = r.row(2).cross(r.row(0));
  return Pose::FromCenter(Eigen::Quaterniond(r), centre);
}

TEST(GeodeticPoseTest, HeadingPitchAndRollInTheEnuFrame) {
  const LocalEnuFrame frame({40.4406, -79.9959, 230});
  const Eigen::Vector3d e = Eigen::Vector3d::UnitX(), n = Eigen::Vector3d::UnitY(), u = Eigen::Vector3d::UnitZ();
  // Level, looking north, 111 m north of the origin and 10 m up.
  const GeodeticPose north = GeodeticPoseOf(frame, CameraAt(Eigen::Vector3d(0, 111, 10), e, n));
  EXPECT_NEAR(north.position.latitude_deg, 40.4416, 2e-5);
  EXPECT_NEAR(north.position.longitude_deg, -79.9959, 1e-9);
  EXPECT_NEAR(north.position.altitude_m, 240, 0.01);
  EXPECT_NEAR(north.heading_deg, 0, 1e-9);
  EXPECT_NEAR(north.pitch_deg, 0, 1e-9);
  EXPECT_NEAR(north.roll_deg, 0, 1e-9);
  // Looking west: heading 270.
  EXPECT_NEAR(GeodeticPoseOf(frame, CameraAt(Eigen::Vector3d::Zero(), n, -e)).heading_deg, 270, 1e-9);
  // Looking east, 10 degrees up.
  const double a = 10 * M_PI / 180;
  const GeodeticPose up =
      GeodeticPoseOf(frame, CameraAt(Eigen::Vector3d::Zero(), -n, std::cos(a) * e + std::sin(a) * u));
  EXPECT_NEAR(up.heading_deg, 90, 1e-9);
  EXPECT_NEAR(up.pitch_deg, 10, 1e-9);
  EXPECT_NEAR(up.roll_deg, 0, 1e-9);
  // Looking north with the image's right side 20 degrees down.
  const double b = 20 * M_PI / 180;
  const GeodeticPose rolled =
      GeodeticPoseOf(frame, CameraAt(Eigen::Vector3d::Zero(), std::cos(b) * e - std::sin(b) * u, n));
  EXPECT_NEAR(rolled.roll_deg, 20, 1e-9);
  EXPECT_NEAR(rolled.heading_deg, 0, 1e-9);
}

TEST(LocalEnuFrameTest, InvalidOriginIsRefused) {
  EXPECT_THROW(LocalEnuFrame({91, 0, 0}), InputError);
  EXPECT_THROW(LocalEnuFrame({0, 0, NAN}), InputError);
}

}  // namespace
}  // namespace proca
