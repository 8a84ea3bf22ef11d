#include "localization/pose_covariance.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include "geometry/camera_projection.h"
#include "geometry/reprojection_cost.h"

namespace proca {
namespace {

// Reprojection error of a fixed point in the covariance's parameters: the
// camera at centre c, rotated by Exp(theta) after the estimate's rotation.
class CentreReprojectionCost {
 public:
  CentreReprojectionCost(const CameraIntrinsics& camera, const Eigen::Vector2d& observed, const Eigen::Vector3d& point,
                         const Eigen::Matrix3d& rotation)
      : cost_(camera, observed), point_(point), rotation_(rotation) {}

  template <typename T>
  bool operator()(const T* theta, const T* c, T* residual) const {
    const T d[3] = {T(point_.x()) - c[0], T(point_.y()) - c[1], T(point_.z()) - c[2]};
    T rotated[3];
    for (int i = 0; i < 3; ++i) {
      rotated[i] = T(rotation_(i, 0)) * d[0] + T(rotation_(i, 1)) * d[1] + T(rotation_(i, 2)) * d[2];
    }
    T p[3];
    ceres::AngleAxisRotatePoint(theta, rotated, p);
    // p is in the camera frame: the shared cost with the identity pose projects it.
    const T identity[4] = {T(1), T(0), T(0), T(0)};
    const T zero[3] = {T(0), T(0), T(0)};
    return cost_(identity, zero, p, residual);
  }

 private:
  ReprojectionCost cost_;
  Eigen::Vector3d point_;
  Eigen::Matrix3d rotation_;
};

}  // namespace

Eigen::Vector3d PoseCovariance::PositionStdM() const { return matrix.diagonal().tail<3>().cwiseMax(0.0).cwiseSqrt(); }

double PoseCovariance::RotationStdDeg() const {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(matrix.topLeftCorner<3, 3>());
  return std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff())) * 180.0 / M_PI;
}

std::optional<PoseCovariance> EstimatePoseCovariance(const Camera& camera,
                                                     const std::vector<Correspondence2d3d>& correspondences,
                                                     const std::vector<int>& inliers, const Pose& pose,
                                                     const PoseRefinementOptions& refinement) {
  double theta[3] = {0, 0, 0};
  const Eigen::Vector3d centre = pose.Center();
  double c[3] = {centre.x(), centre.y(), centre.z()};
  const Eigen::Matrix3d rotation = pose.Rotation();
  const CameraIntrinsics intrinsics = CameraIntrinsics::Of(camera);
  ceres::Problem problem;
  double sum_squares = 0;
  int used = 0;
  for (int i : inliers) {
    const Correspondence2d3d& m = correspondences.at(static_cast<std::size_t>(i));
    const std::optional<double> e = ReprojectionErrorPx(camera, pose, m);
    if (!e) continue;
    sum_squares += *e * *e;
    ++used;
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<CentreReprojectionCost, 2, 3, 3>(
                                 new CentreReprojectionCost(intrinsics, m.pixel, m.point, rotation)),
                             nullptr, theta, c);
  }
  if (used < 4) return std::nullopt;
  std::vector<double> residuals;
  ceres::CRSMatrix crs;
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks = {theta, c};
  if (!problem.Evaluate(evaluate, nullptr, &residuals, nullptr, &crs)) return std::nullopt;
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row) {
    for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k) jacobian(row, crs.cols[k]) = crs.values[k];
  }
  // The refinement's loss and its weight rho'(s) of each residual block.
  const std::unique_ptr<ceres::LossFunction> loss(refinement.loss == RobustLoss::kHuber
                                                      ? static_cast<ceres::LossFunction*>(new ceres::HuberLoss(
                                                            refinement.loss_scale_px))
                                                      : new ceres::CauchyLoss(refinement.loss_scale_px));
  Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Zero(), b = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 0; i < used; ++i) {
    const Eigen::Matrix<double, 2, 6> j = jacobian.middleRows<2>(2 * i);
    const double s = residuals[2 * i] * residuals[2 * i] + residuals[2 * i + 1] * residuals[2 * i + 1];
    double rho[3];
    loss->Evaluate(s, rho);
    a += rho[1] * j.transpose() * j;
    b += rho[1] * rho[1] * j.transpose() * j;
  }
  const Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(a);
  if (!lu.isInvertible()) return std::nullopt;
  const Eigen::Matrix<double, 6, 6> a_inv = lu.inverse();
  PoseCovariance out;
  const double variance = sum_squares / static_cast<double>(2 * used - 6);
  out.residual_sigma_px = std::sqrt(variance);
  out.matrix = variance * a_inv * b * a_inv;
  out.matrix = 0.5 * (out.matrix + out.matrix.transpose()).eval();
  if (!out.matrix.allFinite()) return std::nullopt;
  return out;
}

Eigen::Matrix<double, 6, 1> PoseDifference(const Pose& estimate, const Pose& truth) {
  const Eigen::AngleAxisd r(truth.Rotation() * estimate.Rotation().transpose());
  Eigen::Matrix<double, 6, 1> d;
  d.head<3>() = r.angle() * r.axis();
  d.tail<3>() = truth.Center() - estimate.Center();
  return d;
}

std::optional<double> MahalanobisSquared(const PoseCovariance& covariance, const Eigen::Matrix<double, 6, 1>& d,
                                         bool position_only) {
  if (position_only) {
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(covariance.matrix.bottomRightCorner<3, 3>());
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) return std::nullopt;
    return d.tail<3>().dot(ldlt.solve(d.tail<3>()));
  }
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(covariance.matrix);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) return std::nullopt;
  return d.dot(ldlt.solve(d));
}

}  // namespace proca
