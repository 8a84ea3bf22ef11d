#include "geometry/camera.h"

#include <array>
#include <cmath>
#include <cstdio>

#include <Eigen/LU>

#include "core/input_error.h"

namespace proca {
namespace {

struct ModelInfo {
  CameraModel model;
  std::string_view name;
  std::size_t num_params;
  std::string_view param_names;
};

constexpr std::array<ModelInfo, 5> kModels = {{
    {CameraModel::kSimplePinhole, "SIMPLE_PINHOLE", 3, "f, cx, cy"},
    {CameraModel::kPinhole, "PINHOLE", 4, "fx, fy, cx, cy"},
    {CameraModel::kSimpleRadial, "SIMPLE_RADIAL", 4, "f, cx, cy, k"},
    {CameraModel::kRadial, "RADIAL", 5, "f, cx, cy, k1, k2"},
    {CameraModel::kOpenCV, "OPENCV", 8, "fx, fy, cx, cy, k1, k2, p1, p2"},
}};

const ModelInfo& Info(CameraModel model) {
  for (const ModelInfo& info : kModels) {
    if (info.model == model) return info;
  }
  throw InputError("unknown camera model id " + std::to_string(static_cast<int>(model)));
}

// Models whose first parameter is a single focal length shared by x and y.
bool HasSingleFocal(CameraModel model) {
  return model == CameraModel::kSimplePinhole || model == CameraModel::kSimpleRadial ||
         model == CameraModel::kRadial;
}

constexpr int kMaxUndistortIterations = 100;
constexpr double kUndistortTolerance = 1e-9;

}  // namespace

std::string_view CameraModelName(CameraModel model) { return Info(model).name; }

CameraModel CameraModelFromName(std::string_view name) {
  for (const ModelInfo& info : kModels) {
    if (info.name == name) return info.model;
  }
  throw InputError("unknown camera model '" + std::string(name) +
                   "' (known: " + KnownCameraModels() + ")");
}

CameraModel CameraModelFromId(int id) {
  for (const ModelInfo& info : kModels) {
    if (static_cast<int>(info.model) == id) return info.model;
  }
  throw InputError("unsupported COLMAP camera model id " + std::to_string(id) +
                   " (known: " + KnownCameraModels() + ")");
}

std::size_t CameraModelNumParams(CameraModel model) { return Info(model).num_params; }

std::string_view CameraModelParamNames(CameraModel model) { return Info(model).param_names; }

std::string KnownCameraModels() {
  std::string out;
  for (const ModelInfo& info : kModels) {
    if (!out.empty()) out += ", ";
    out += info.name;
  }
  return out;
}

Camera::Camera(CameraModel model, int width, int height, std::vector<double> params)
    : model_(model), width_(width), height_(height), params_(std::move(params)) {
  const ModelInfo& info = Info(model);
  if (params_.size() != info.num_params) {
    throw InputError(std::string(info.name) + " takes " + std::to_string(info.num_params) +
                     " parameters (" + std::string(info.param_names) + "), got " +
                     std::to_string(params_.size()));
  }
  if (width_ <= 0 || height_ <= 0) {
    throw InputError("camera size must be positive, got " + std::to_string(width_) + "x" +
                     std::to_string(height_));
  }
  for (double p : params_) {
    if (!std::isfinite(p)) throw InputError("camera parameters must be finite");
  }
  if (FocalX() <= 0 || FocalY() <= 0) throw InputError("focal length must be positive");
}

double Camera::FocalX() const { return params_[0]; }
double Camera::FocalY() const { return HasSingleFocal(model_) ? params_[0] : params_[1]; }
double Camera::PrincipalX() const { return HasSingleFocal(model_) ? params_[1] : params_[2]; }
double Camera::PrincipalY() const { return HasSingleFocal(model_) ? params_[2] : params_[3]; }

bool Camera::HasDistortion() const {
  switch (model_) {
    case CameraModel::kSimplePinhole:
    case CameraModel::kPinhole:
      return false;
    case CameraModel::kSimpleRadial:
      return params_[3] != 0;
    case CameraModel::kRadial:
      return params_[3] != 0 || params_[4] != 0;
    case CameraModel::kOpenCV:
      return params_[4] != 0 || params_[5] != 0 || params_[6] != 0 || params_[7] != 0;
  }
  return false;
}

Eigen::Vector2d Camera::DistortWithJacobian(const Eigen::Vector2d& u,
                                            Eigen::Matrix2d* jacobian) const {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0;
  switch (model_) {
    case CameraModel::kSimplePinhole:
    case CameraModel::kPinhole:
      break;
    case CameraModel::kSimpleRadial:
      k1 = params_[3];
      break;
    case CameraModel::kRadial:
      k1 = params_[3];
      k2 = params_[4];
      break;
    case CameraModel::kOpenCV:
      k1 = params_[4];
      k2 = params_[5];
      p1 = params_[6];
      p2 = params_[7];
      break;
  }
  const double x = u.x(), y = u.y();
  const double x2 = x * x, y2 = y * y, xy = x * y, r2 = x2 + y2;
  const double radial = 1.0 + k1 * r2 + k2 * r2 * r2;
  const Eigen::Vector2d d(x * radial + 2 * p1 * xy + p2 * (r2 + 2 * x2),
                          y * radial + p1 * (r2 + 2 * y2) + 2 * p2 * xy);
  if (jacobian != nullptr) {
    // d(radial)/dx = (2 k1 + 4 k2 r2) x, likewise for y.
    const double dradial = 2 * k1 + 4 * k2 * r2;
    (*jacobian)(0, 0) = radial + x2 * dradial + 2 * p1 * y + 6 * p2 * x;
    (*jacobian)(0, 1) = xy * dradial + 2 * p1 * x + 2 * p2 * y;
    (*jacobian)(1, 0) = xy * dradial + 2 * p1 * x + 2 * p2 * y;
    (*jacobian)(1, 1) = radial + y2 * dradial + 6 * p1 * y + 2 * p2 * x;
  }
  return d;
}

Eigen::Vector2d Camera::Distort(const Eigen::Vector2d& undistorted) const {
  return DistortWithJacobian(undistorted, nullptr);
}

std::optional<Eigen::Vector2d> Camera::Undistort(const Eigen::Vector2d& distorted) const {
  if (!distorted.allFinite()) return std::nullopt;
  if (!HasDistortion()) return distorted;
  Eigen::Vector2d u = distorted;
  Eigen::Matrix2d jacobian;
  for (int i = 0; i < kMaxUndistortIterations; ++i) {
    const Eigen::Vector2d residual = DistortWithJacobian(u, &jacobian) - distorted;
    if (residual.norm() < 1e-14 * (1.0 + distorted.norm())) return u;
    const double det = jacobian.determinant();
    if (!(std::abs(det) > 1e-12)) break;  // the polynomial folds over here
    u -= jacobian.inverse() * residual;
    if (!u.allFinite()) return std::nullopt;
  }
  // Newton converges quadratically; if it stalled slightly above the strict
  // tolerance the result is still usable as long as it meets 1e-9.
  if ((Distort(u) - distorted).norm() < kUndistortTolerance && u.allFinite()) return u;
  return std::nullopt;
}

Eigen::Vector2d Camera::NormalizedToImage(const Eigen::Vector2d& undistorted) const {
  const Eigen::Vector2d d = Distort(undistorted);
  return {FocalX() * d.x() + PrincipalX(), FocalY() * d.y() + PrincipalY()};
}

std::optional<Eigen::Vector2d> Camera::ImageToNormalized(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d d((pixel.x() - PrincipalX()) / FocalX(),
                          (pixel.y() - PrincipalY()) / FocalY());
  return Undistort(d);
}

std::optional<Eigen::Vector2d> Camera::Project(const Eigen::Vector3d& point_cam) const {
  if (!(point_cam.z() > 0) || !point_cam.allFinite()) return std::nullopt;
  return NormalizedToImage(point_cam.head<2>() / point_cam.z());
}

std::optional<Eigen::Vector3d> Camera::Unproject(const Eigen::Vector2d& pixel) const {
  const std::optional<Eigen::Vector2d> n = ImageToNormalized(pixel);
  if (!n) return std::nullopt;
  return Eigen::Vector3d(n->x(), n->y(), 1.0).normalized();
}

Camera Camera::Rescaled(int new_width, int new_height) const {
  const double sx = static_cast<double>(new_width) / width_;
  const double sy = static_cast<double>(new_height) / height_;
  std::vector<double> p = params_;
  if (HasSingleFocal(model_)) {
    // One focal length cannot follow two different scale factors.
    if (std::abs(sx - sy) > 1e-9 * std::max(sx, sy)) {
      throw InputError(std::string(CameraModelName(model_)) +
                       " has one focal length and cannot be rescaled anisotropically");
    }
    p[0] *= sx;
    p[1] *= sx;
    p[2] *= sy;
  } else {
    p[0] *= sx;
    p[1] *= sy;
    p[2] *= sx;
    p[3] *= sy;
  }
  return Camera(model_, new_width, new_height, std::move(p));
}

bool Camera::operator==(const Camera& other) const {
  return model_ == other.model_ && width_ == other.width_ && height_ == other.height_ &&
         params_ == other.params_;
}

std::string DistortionProblem(const Camera& camera) {
  if (!camera.HasDistortion()) return "";
  const double cx = camera.PrincipalX(), cy = camera.PrincipalY();
  const double w = camera.width(), h = camera.height();
  constexpr int kSteps = 64;
  // Rays to the corners and the middles of the sides.
  const double ends[8][2] = {{0, 0}, {w, 0}, {0, h}, {w, h}, {w / 2, 0}, {w / 2, h}, {0, h / 2}, {w, h / 2}};
  for (const auto& end : ends) {
    double previous = -1;
    for (int k = 1; k <= kSteps; ++k) {
      const double x = cx + (end[0] - cx) * k / kSteps, y = cy + (end[1] - cy) * k / kSteps;
      const Eigen::Vector2d d((x - cx) / camera.FocalX(), (y - cy) / camera.FocalY());
      const std::optional<Eigen::Vector2d> u = camera.Undistort(d);
      char where[64];
      std::snprintf(where, sizeof where, "pixel (%.0f, %.0f)", x, y);
      if (!u) return std::string("the distortion cannot be inverted at ") + where;
      const double r = u->norm();
      if (r <= previous) return std::string("the distortion folds back (is not monotonic) at ") + where;
      previous = r;
      if (k == kSteps && d.norm() > 0) {
        const double factor = r / d.norm();
        if (factor > 3 || factor < 1.0 / 3) {
          char text[160];
          std::snprintf(text, sizeof text,
                        "the distortion scales the field of view by %.3g at %s (no lens does more than 3)", factor,
                        where);
          return text;
        }
      }
    }
  }
  return "";
}

}  // namespace proca
