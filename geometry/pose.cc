#include "geometry/pose.h"

#include <cmath>

namespace proca {

Pose::Pose() : q_(Eigen::Quaterniond::Identity()), t_(Eigen::Vector3d::Zero()) {}

Pose::Pose(const Eigen::Quaterniond& q_world_to_cam, const Eigen::Vector3d& t) : q_(q_world_to_cam), t_(t) {
  // Already-unit quaternions are kept bit for bit, so that reading and
  // writing a pose file, a map store or a localize log does not drift in the
  // last digit. A normalised quaternion's squared norm is up to 6.7e-16 off
  // 1 (measured over 2e7 random ones); at the 4e-16 this once was, 1.6 % of
  // them were normalised again when read back, and the submission that
  // `proca localize` rebuilds from its log differed from the pose the
  // library returned.
  if (std::abs(q_.squaredNorm() - 1.0) > 2e-15) q_.normalize();
  // One canonical sign, so written files do not flip between q and -q.
  if (q_.w() < 0) q_.coeffs() = -q_.coeffs();
}

Pose::Pose(const Eigen::Matrix3d& r_world_to_cam, const Eigen::Vector3d& t)
    : Pose(Eigen::Quaterniond(r_world_to_cam), t) {}

Pose Pose::FromCenter(const Eigen::Quaterniond& q_world_to_cam,
                      const Eigen::Vector3d& center) {
  const Eigen::Quaterniond q = q_world_to_cam.normalized();
  return Pose(q, -(q * center));
}

Pose Pose::FromCameraToWorld(const Eigen::Matrix<double, 3, 4>& cam_to_world) {
  const Eigen::Matrix3d r_cw = cam_to_world.leftCols<3>();
  const Eigen::Vector3d center = cam_to_world.col(3);
  const Eigen::Matrix3d r_wc = r_cw.transpose();
  return Pose(r_wc, -(r_wc * center));
}

Eigen::Matrix<double, 3, 4> Pose::ToCameraToWorld() const {
  Eigen::Matrix<double, 3, 4> m;
  m.leftCols<3>() = Rotation().transpose();
  m.col(3) = Center();
  return m;
}

Eigen::Vector3d Pose::Center() const { return -(q_.conjugate() * t_); }

Eigen::Matrix<double, 3, 4> Pose::Matrix() const {
  Eigen::Matrix<double, 3, 4> m;
  m.leftCols<3>() = Rotation();
  m.col(3) = t_;
  return m;
}

Pose Pose::operator*(const Pose& other) const {
  return Pose(q_ * other.q_, q_ * other.t_ + t_);
}

Pose Pose::Inverse() const {
  const Eigen::Quaterniond q_inv = q_.conjugate();
  return Pose(q_inv, -(q_inv * t_));
}

}  // namespace proca
