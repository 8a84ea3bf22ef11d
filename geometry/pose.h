// Rigid transforms with COLMAP's convention (docs/conventions.md): a Pose maps world
// points into the camera frame, x_cam = R * X_world + t, and its rotation is
// stored as a unit Hamilton quaternion (w, x, y, z). Camera frame: x right,
// y down, z forward.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace proca {

class Pose {
 public:
  // Identity.
  Pose();
  // Normalises q; q must not be zero (callers that parse input check that).
  Pose(const Eigen::Quaterniond& q_world_to_cam, const Eigen::Vector3d& t);
  Pose(const Eigen::Matrix3d& r_world_to_cam, const Eigen::Vector3d& t);

  // From a rotation and the camera centre C in world coordinates (t = -R C),
  // as CMU-Seasons ground-truth files store it.
  static Pose FromCenter(const Eigen::Quaterniond& q_world_to_cam,
                         const Eigen::Vector3d& center);

  // OpenGV's absolute-pose result is camera-to-world: [R_cw | C] with
  // X_world = R_cw * x_cam + C.
  static Pose FromCameraToWorld(const Eigen::Matrix<double, 3, 4>& cam_to_world);
  Eigen::Matrix<double, 3, 4> ToCameraToWorld() const;

  const Eigen::Quaterniond& Quaternion() const { return q_; }
  Eigen::Matrix3d Rotation() const { return q_.toRotationMatrix(); }
  const Eigen::Vector3d& Translation() const { return t_; }
  Eigen::Vector3d Center() const;
  Eigen::Matrix<double, 3, 4> Matrix() const;

  // World point to camera frame.
  Eigen::Vector3d Transform(const Eigen::Vector3d& x) const { return q_ * x + t_; }

  // (a * b) applies b first, then a: if b maps world→rig and a maps rig→cam,
  // a * b maps world→cam.
  Pose operator*(const Pose& other) const;
  Pose Inverse() const;

 private:
  Eigen::Quaterniond q_;
  Eigen::Vector3d t_;
};

}  // namespace proca
