// Ceres cost functions for pose refinement (and bundle adjustment).
// Private to the libraries that link Ceres: include only from .cc files.
#pragma once

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Core>

#include "geometry/camera_projection.h"

namespace proca {

// Reprojection error in pixels of a world point X seen at `observed` by a
// camera with world-to-camera rotation q (w, x, y, z; unit, kept so by
// ceres::QuaternionManifold) and translation t. Points at or behind the
// camera make the evaluation fail, which Ceres treats as a rejected step.
class ReprojectionCost {
 public:
  ReprojectionCost(const CameraIntrinsics& camera, const Eigen::Vector2d& observed)
      : camera_(camera), observed_(observed) {}

  template <typename T>
  bool operator()(const T* q, const T* t, const T* X, T* residual) const {
    T p[3];
    ceres::UnitQuaternionRotatePoint(q, X, p);
    p[0] += t[0];
    p[1] += t[1];
    p[2] += t[2];
    if (!(p[2] > T(1e-9))) return false;
    T u, v;
    NormalizedToPixel(camera_, T(p[0] / p[2]), T(p[1] / p[2]), &u, &v);
    residual[0] = u - observed_.x();
    residual[1] = v - observed_.y();
    return true;
  }

  // Pose and point both free (bundle adjustment).
  static ceres::CostFunction* Create(const CameraIntrinsics& camera, const Eigen::Vector2d& observed) {
    return new ceres::AutoDiffCostFunction<ReprojectionCost, 2, 4, 3, 3>(new ReprojectionCost(camera, observed));
  }

 private:
  CameraIntrinsics camera_;
  Eigen::Vector2d observed_;
};

// The same error with the point fixed (pose-only refinement): the point is
// a constant of the functor, not a parameter block.
class PoseReprojectionCost {
 public:
  PoseReprojectionCost(const CameraIntrinsics& camera, const Eigen::Vector2d& observed, const Eigen::Vector3d& point)
      : cost_(camera, observed), point_(point) {}

  template <typename T>
  bool operator()(const T* q, const T* t, T* residual) const {
    const T X[3] = {T(point_.x()), T(point_.y()), T(point_.z())};
    return cost_(q, t, X, residual);
  }

  static ceres::CostFunction* Create(const CameraIntrinsics& camera, const Eigen::Vector2d& observed,
                                     const Eigen::Vector3d& point) {
    return new ceres::AutoDiffCostFunction<PoseReprojectionCost, 2, 4, 3>(
        new PoseReprojectionCost(camera, observed, point));
  }

 private:
  ReprojectionCost cost_;
  Eigen::Vector3d point_;
};

// The same error for one camera of a rig whose pose is refined: the point
// goes world -> rig by the parameters, rig -> camera by the camera's fixed
// place on the rig (q_cam_from_rig: w, x, y, z).
class RigPoseReprojectionCost {
 public:
  RigPoseReprojectionCost(const CameraIntrinsics& camera, const Eigen::Vector2d& observed, const Eigen::Vector3d& point,
                          const Eigen::Vector4d& q_cam_from_rig, const Eigen::Vector3d& t_cam_from_rig)
      : cost_(camera, observed), point_(point), q_cam_(q_cam_from_rig), t_cam_(t_cam_from_rig) {}

  template <typename T>
  bool operator()(const T* q, const T* t, T* residual) const {
    const T X[3] = {T(point_.x()), T(point_.y()), T(point_.z())};
    T in_rig[3];
    ceres::UnitQuaternionRotatePoint(q, X, in_rig);
    for (int k = 0; k < 3; ++k) in_rig[k] += t[k];
    // The camera's place on the rig as the "pose" of a fixed point.
    const T q_cam[4] = {T(q_cam_[0]), T(q_cam_[1]), T(q_cam_[2]), T(q_cam_[3])};
    const T t_cam[3] = {T(t_cam_.x()), T(t_cam_.y()), T(t_cam_.z())};
    return cost_(q_cam, t_cam, in_rig, residual);
  }

  static ceres::CostFunction* Create(const CameraIntrinsics& camera, const Eigen::Vector2d& observed,
                                     const Eigen::Vector3d& point, const Eigen::Vector4d& q_cam_from_rig,
                                     const Eigen::Vector3d& t_cam_from_rig) {
    return new ceres::AutoDiffCostFunction<RigPoseReprojectionCost, 2, 4, 3>(
        new RigPoseReprojectionCost(camera, observed, point, q_cam_from_rig, t_cam_from_rig));
  }

 private:
  ReprojectionCost cost_;
  Eigen::Vector3d point_;
  Eigen::Vector4d q_cam_;
  Eigen::Vector3d t_cam_;
};

}  // namespace proca
