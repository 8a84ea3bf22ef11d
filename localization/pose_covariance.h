// How far to trust a refined pose: the covariance of its six degrees of
// freedom from the inliers' reprojection residuals (the pose-only problem,
// the 3D points taken as exact), and the
// Mahalanobis distance of a known true pose from it (for checking that the
// covariance is calibrated).
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "geometry/camera.h"
#include "geometry/pose.h"
#include "localization/pose_refinement.h"

namespace proca {

// Parameters [theta, c]: theta (radians) perturbs the world-to-camera
// rotation on the left, in the camera frame (R = Exp(theta) R_estimate);
// c (metres) is the camera centre in the world frame.
struct PoseCovariance {
  Eigen::Matrix<double, 6, 6> matrix = Eigen::Matrix<double, 6, 6>::Zero();
  // The reprojection error scale the unit-residual covariance is scaled by:
  // the inliers' RMS residual with 2n - 6 degrees of freedom.
  double residual_sigma_px = 0;

  // Standard deviations of the centre's world x, y, z (m).
  Eigen::Vector3d PositionStdM() const;
  // Standard deviation of the rotation about its least certain axis (deg).
  double RotationStdDeg() const;
};

// The covariance of the estimator the refinement is — robust least squares
// under `refinement`'s loss — at its solution `pose`: the sandwich A^-1 B
// A^-1 with A = sum w_i J_i^T J_i, B = s^2 sum w_i^2 J_i^T J_i, w_i the
// loss's weight of residual i (Ceres evaluates the Jacobians J_i) and s^2
// the residual variance, sum of squares over 2n - 6. (The plain
// least-squares (J^T J)^-1 s^2 understates it: a 1 px Cauchy loss
// down-weights the many 1-2 px residuals of 1 px noise; measured in the
// tests.) nullopt with fewer than four usable inliers (2n residuals must
// exceed the six parameters) or a singular problem.
std::optional<PoseCovariance> EstimatePoseCovariance(const Camera& camera,
                                                     const std::vector<Correspondence2d3d>& correspondences,
                                                     const std::vector<int>& inliers, const Pose& pose,
                                                     const PoseRefinementOptions& refinement = {});

// `truth` relative to `estimate` in the covariance's parameters:
// theta = Log(R_truth R_estimate^T), c = c_truth - c_estimate.
Eigen::Matrix<double, 6, 1> PoseDifference(const Pose& estimate, const Pose& truth);

// Squared Mahalanobis distance of a difference: of the centre alone (chi^2
// with 3 degrees of freedom if calibrated) or of all six. nullopt for a
// singular block.
std::optional<double> MahalanobisSquared(const PoseCovariance& covariance, const Eigen::Matrix<double, 6, 1>& d,
                                         bool position_only);

}  // namespace proca
