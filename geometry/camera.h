// Camera models with COLMAP's names, ids and parameter orders, so that
// intrinsics read from COLMAP, CMU-Seasons or hloc mean the same thing here.
//
//   SIMPLE_PINHOLE  f, cx, cy
//   PINHOLE         fx, fy, cx, cy
//   SIMPLE_RADIAL   f, cx, cy, k
//   RADIAL          f, cx, cy, k1, k2
//   OPENCV          fx, fy, cx, cy, k1, k2, p1, p2
//
// Pixel coordinates follow COLMAP: the centre of the top-left pixel is
// (0.5, 0.5). "Normalized" coordinates are (x/z, y/z) of a camera-frame point
// before distortion.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace proca {

enum class CameraModel {
  kSimplePinhole = 0,
  kPinhole = 1,
  kSimpleRadial = 2,
  kRadial = 3,
  kOpenCV = 4,
};

std::string_view CameraModelName(CameraModel model);
// Throws InputError naming the known models.
CameraModel CameraModelFromName(std::string_view name);
// COLMAP's numeric model id (cameras.bin, database.db). Throws InputError.
CameraModel CameraModelFromId(int id);
std::size_t CameraModelNumParams(CameraModel model);
// Comma-separated parameter names, for messages and docs.
std::string_view CameraModelParamNames(CameraModel model);
// "SIMPLE_PINHOLE, PINHOLE, ..." for error messages.
std::string KnownCameraModels();

class Camera {
 public:
  // Throws InputError if the parameter count is wrong, a parameter is not
  // finite, the size is not positive or a focal length is not positive.
  Camera(CameraModel model, int width, int height, std::vector<double> params);

  CameraModel model() const { return model_; }
  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<double>& params() const { return params_; }

  double FocalX() const;
  double FocalY() const;
  double PrincipalX() const;
  double PrincipalY() const;
  bool HasDistortion() const;

  // Normalized undistorted -> normalized distorted.
  Eigen::Vector2d Distort(const Eigen::Vector2d& undistorted) const;
  // Inverse of Distort by Newton's method. Returns nullopt when it does not
  // converge to a residual below 1e-9 (normalized units), e.g. far outside
  // the region where the distortion polynomial is invertible.
  std::optional<Eigen::Vector2d> Undistort(const Eigen::Vector2d& distorted) const;

  // Normalized undistorted -> pixel (distortion applied).
  Eigen::Vector2d NormalizedToImage(const Eigen::Vector2d& undistorted) const;
  // Pixel -> normalized undistorted; nullopt if undistortion fails.
  std::optional<Eigen::Vector2d> ImageToNormalized(const Eigen::Vector2d& pixel) const;

  // Camera-frame point -> pixel; nullopt for points not in front (z <= 0).
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point_cam) const;
  // Pixel -> unit bearing vector in the camera frame (z > 0).
  std::optional<Eigen::Vector3d> Unproject(const Eigen::Vector2d& pixel) const;

  // The same camera for an image resized to new_width x new_height: focal
  // lengths and principal point scale with the size, distortion does not.
  Camera Rescaled(int new_width, int new_height) const;

  bool operator==(const Camera& other) const;
  bool operator!=(const Camera& other) const { return !(*this == other); }

 private:
  // Distortion and its 2x2 Jacobian with respect to the undistorted point.
  Eigen::Vector2d DistortWithJacobian(const Eigen::Vector2d& u, Eigen::Matrix2d* jacobian) const;

  CameraModel model_;
  int width_;
  int height_;
  std::vector<double> params_;
};

// Empty when the camera's distortion is a plausible lens over its whole
// image: every pixel undistorts, the undistorted radius grows along every
// ray from the principal point to the border (the model is monotonic, so
// one pixel is one direction), and at the border it is within a factor of 3
// of the distorted radius. Else what is wrong, for an error message.
// Cameras read from user files are checked with it (a k1 of 1e6 otherwise
// "localizes" a query hundreds of metres off).
std::string DistortionProblem(const Camera& camera);

}  // namespace proca
