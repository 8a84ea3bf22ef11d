// The GPS adjustment's working state (gps_adjustment.h): poses as Ceres
// parameter blocks, points with their observations. Private to mapping/.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "geometry/pose.h"

namespace proca {

struct PointObservation {
  std::uint32_t image_id;
  std::uint32_t point2d_idx;
};

struct BundlePoint {
  Eigen::Vector3d xyz;
  std::array<std::uint8_t, 3> rgb;
  std::vector<PointObservation> obs;
};

struct BundlePose {
  double q[4];
  double t[3];
  Eigen::Matrix<double, 3, 4> P() const {
    const Eigen::Quaterniond qq(q[0], q[1], q[2], q[3]);
    Eigen::Matrix<double, 3, 4> m;
    m.leftCols<3>() = qq.normalized().toRotationMatrix();
    m.col(3) = Eigen::Vector3d(t[0], t[1], t[2]);
    return m;
  }
  Eigen::Vector3d Centre() const {
    const Eigen::Matrix<double, 3, 4> m = P();
    return -m.leftCols<3>().transpose() * m.col(3);
  }
  Pose ToPose() const {
    return Pose(Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized(), Eigen::Vector3d(t[0], t[1], t[2]));
  }
};

}  // namespace proca
