// A camera's intrinsics as plain numbers, and the projection of a
// normalized point to pixels written as a template so that Ceres can
// differentiate it automatically. Same formulas as Camera::NormalizedToImage
// (a test keeps them equal).
#pragma once

#include "geometry/camera.h"

namespace proca {

struct CameraIntrinsics {
  double fx = 1, fy = 1, cx = 0, cy = 0;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0;  // zero where the model has none

  static CameraIntrinsics Of(const Camera& camera) {
    CameraIntrinsics c;
    c.fx = camera.FocalX();
    c.fy = camera.FocalY();
    c.cx = camera.PrincipalX();
    c.cy = camera.PrincipalY();
    const std::vector<double>& p = camera.params();
    switch (camera.model()) {
      case CameraModel::kSimplePinhole:
      case CameraModel::kPinhole:
        break;
      case CameraModel::kSimpleRadial:
        c.k1 = p[3];
        break;
      case CameraModel::kRadial:
        c.k1 = p[3];
        c.k2 = p[4];
        break;
      case CameraModel::kOpenCV:
        c.k1 = p[4];
        c.k2 = p[5];
        c.p1 = p[6];
        c.p2 = p[7];
        break;
    }
    return c;
  }
};

// Normalized undistorted (x, y) -> pixel (u, v), distortion applied.
template <typename T>
void NormalizedToPixel(const CameraIntrinsics& c, const T& x, const T& y, T* u, T* v) {
  const T x2 = x * x, y2 = y * y, xy = x * y, r2 = x2 + y2;
  const T radial = T(1.0) + c.k1 * r2 + c.k2 * r2 * r2;
  const T dx = x * radial + 2.0 * c.p1 * xy + c.p2 * (r2 + 2.0 * x2);
  const T dy = y * radial + c.p1 * (r2 + 2.0 * y2) + 2.0 * c.p2 * xy;
  *u = c.fx * dx + c.cx;
  *v = c.fy * dy + c.cy;
}

}  // namespace proca
