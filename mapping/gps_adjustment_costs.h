// The GPS adjustment's Ceres cost functors (gps_adjustment.h): the model's
// rotation onto GPS directions and the horizon, the camera centres' GPS
// priors, a level camera, a smooth path, and a rigid rig. Private to
// mapping/ (includes Ceres).
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <ceres/rotation.h>

#include "mapping/rotation_residual.h"

namespace proca {

// y = R(q) v for a constant vector v.
template <typename T>
void RotateConstant(const T* q, const Eigen::Vector3d& v, T* y) {
  const T x[3] = {T(v.x()), T(v.y()), T(v.z())};
  ceres::UnitQuaternionRotatePoint(q, x, y);
}

// r = w (R a - b): a model direction rotated onto its GPS direction.
struct DirectionCost {
  Eigen::Vector3d a, b;
  double w;
  template <typename T>
  bool operator()(const T* q, T* r) const {
    T y[3];
    RotateConstant(q, a, y);
    for (int k = 0; k < 3; ++k) r[k] = T(w) * (y[k] - T(b[k]));
    return true;
  }
};

// r = w (R x)·up: a camera's x axis (model frame) horizontal in ENU.
struct HorizonCost {
  Eigen::Vector3d x;
  double w;
  template <typename T>
  bool operator()(const T* q, T* r) const {
    T y[3];
    RotateConstant(q, x, y);
    r[0] = T(w) * y[2];
    return true;
  }
};

// C = -R^T t: the centre of a world-to-camera pose (q, t).
template <typename T>
void CentreOf(const T* q, const T* t, T* c) {
  const T conj[4] = {q[0], -q[1], -q[2], -q[3]};
  ceres::UnitQuaternionRotatePoint(conj, t, c);
  for (int k = 0; k < 3; ++k) c[k] = -c[k];
}

// r = w (C_a - 2 C_b + C_c) for three consecutive images of one camera: a
// vehicle's path is smooth, its frames evenly spaced along it.
struct SmoothPathCost {
  double w;
  template <typename T>
  bool operator()(const T* qa, const T* ta, const T* qb, const T* tb, const T* qc, const T* tc, T* r) const {
    T a[3], b[3], c[3];
    CentreOf(qa, ta, a);
    CentreOf(qb, tb, b);
    CentreOf(qc, tc, c);
    for (int k = 0; k < 3; ++k) r[k] = T(w) * (a[k] - T(2) * b[k] + c[k]);
    return true;
  }
};

// The camera centre C = -R^T t pulled to its GPS position, 1/sigma per axis.
struct CentrePriorCost {
  Eigen::Vector3d g;
  double w;
  template <typename T>
  bool operator()(const T* q, const T* t, T* r) const {
    T c[3];
    CentreOf(q, t, c);
    for (int k = 0; k < 3; ++k) r[k] = T(w) * (c[k] - T(g[k]));
    return true;
  }
};

// r = w (R^T e_x)·up for a world-to-camera q: the camera's x axis level.
// Along a nearly straight road the GPS priors leave the roll of the whole
// model about the road free; this prior decides it.
constexpr double kLevelSigmaRad = 2.0 * M_PI / 180;  // how level a vehicle camera is

struct LevelCameraCost {
  double w;
  template <typename T>
  bool operator()(const T* q, T* r) const {
    const T conj[4] = {q[0], -q[1], -q[2], -q[3]};
    const T ex[3] = {T(1), T(0), T(0)};
    T x[3];
    ceres::UnitQuaternionRotatePoint(conj, ex, x);
    r[0] = T(w) * x[2];
    return true;
  }
};

// A rigid rig, image b tied to its frame's reference image a. The offset:
// b's centre seen from a, R_a (C_b - C_a), against the rig's t_rel (metres).
struct RigOffsetCost {
  double w;
  template <typename T>
  bool operator()(const T* qa, const T* ta, const T* qb, const T* tb, const T* tr, T* r) const {
    T ca[3], cb[3], d[3], seen[3];
    CentreOf(qa, ta, ca);
    CentreOf(qb, tb, cb);
    for (int k = 0; k < 3; ++k) d[k] = cb[k] - ca[k];
    ceres::UnitQuaternionRotatePoint(qa, d, seen);
    for (int k = 0; k < 3; ++k) r[k] = T(w) * (seen[k] - tr[k]);
    return true;
  }
};

// The rotation between R_b R_a^T and the rig's R_rel (radians, small angle).
struct RigRotationCost {
  double w;
  template <typename T>
  bool operator()(const T* qa, const T* qb, const T* qr, T* r) const {
    T ba[4];
    RelativeRotation(qa, qb, ba);
    RotationResidual(qr, ba, w, r);
    return true;
  }
};

}  // namespace proca
