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

}  // namespace proca
