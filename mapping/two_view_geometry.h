// The geometric verification COLMAP's matchers store per image pair
// (database.db, table two_view_geometries), and the relative pose of a
// calibrated pair recovered from its essential matrix.
#pragma once

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace proca {

// COLMAP's TwoViewGeometry::ConfigurationType values proca reads.
enum class TwoViewConfig : int {
  kCalibrated = 2,  // an essential matrix explains the inliers
};

struct TwoViewGeometry {
  std::uint32_t image_id1 = 0, image_id2 = 0;  // image_id1 < image_id2, as COLMAP stores them
  int config = 0;
  // x2^T E x1 = 0 for normalized image points of image 1 and image 2;
  // E = [t]x R with x_2 = R x_1 + t. Zero when COLMAP stored none.
  Eigen::Matrix3d essential = Eigen::Matrix3d::Zero();
  // The inlier matches: (point2D index in image 1, in image 2).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> matches;
};

// The relative pose x_2 = R x_1 + t (|t| = 1) of a calibrated pair.
struct RelativePose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  int in_front = 0;  // correspondences triangulated in front of both cameras
};

// Of the four decompositions of `essential`, the one that puts most of the
// correspondences (normalized coordinates, x1[k] <-> x2[k]) in front of
// both cameras; none when fewer than half of them are.
std::optional<RelativePose> RelativePoseFromEssential(const Eigen::Matrix3d& essential,
                                                      const std::vector<Eigen::Vector2d>& x1,
                                                      const std::vector<Eigen::Vector2d>& x2);

}  // namespace proca
