#include "mapping/two_view_geometry.h"

#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

namespace proca {
namespace {

// Depths of a correspondence in both cameras (midpoint of the two rays).
bool InFront(const Eigen::Matrix3d& r, const Eigen::Vector3d& t, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector3d f1 = a.homogeneous(), f2 = r.transpose() * b.homogeneous();  // both in camera 1's frame
  const Eigen::Vector3d c2 = -r.transpose() * t;                                      // camera 2's centre there
  // Solve d1 f1 - d2 f2 = c2 in the least-squares sense.
  Eigen::Matrix<double, 3, 2> m;
  m.col(0) = f1;
  m.col(1) = -f2;
  const Eigen::Matrix2d n = m.transpose() * m;
  if (std::abs(n.determinant()) < 1e-12) return false;  // parallel rays: no depth
  const Eigen::Vector2d d = n.inverse() * (m.transpose() * c2);
  return d[0] > 0 && d[1] > 0;
}

}  // namespace

std::optional<RelativePose> RelativePoseFromEssential(const Eigen::Matrix3d& essential,
                                                      const std::vector<Eigen::Vector2d>& x1,
                                                      const std::vector<Eigen::Vector2d>& x2) {
  if (x1.size() != x2.size() || x1.empty() || !essential.allFinite() || essential.norm() < 1e-12) return std::nullopt;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(essential, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d u = svd.matrixU(), v = svd.matrixV();
  if (u.determinant() < 0) u = -u;
  if (v.determinant() < 0) v = -v;
  Eigen::Matrix3d w;
  w << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const Eigen::Matrix3d ra = u * w * v.transpose(), rb = u * w.transpose() * v.transpose();
  const Eigen::Vector3d tu = u.col(2).normalized();
  RelativePose best;
  for (const Eigen::Matrix3d& r : {ra, rb}) {
    for (const Eigen::Vector3d& t : {Eigen::Vector3d(tu), Eigen::Vector3d(-tu)}) {
      int n = 0;
      for (std::size_t k = 0; k < x1.size(); ++k) n += InFront(r, t, x1[k], x2[k]);
      if (n > best.in_front) best = {r, t, n};
    }
  }
  if (2 * best.in_front < static_cast<int>(x1.size())) return std::nullopt;
  return best;
}

}  // namespace proca
