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

TEST(LocalEnuFrameTest, InvalidOriginIsRefused) {
  EXPECT_THROW(LocalEnuFrame({91, 0, 0}), InputError);
  EXPECT_THROW(LocalEnuFrame({0, 0, NAN}), InputError);
}

}  // namespace
}  // namespace proca
