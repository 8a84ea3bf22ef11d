#include "mapping/vehicle_rotations.h"

#include <array>
#include <cmath>

#include <ceres/ceres.h>
#include <Eigen/Geometry>

#include "mapping/rotation_residual.h"

namespace proca {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The most agreed-on direction: the one with most others within 10
// degrees, averaged with those.
Eigen::Vector3d RobustMeanDirection(const std::vector<Eigen::Vector3d>& dirs) {
  const double cos10 = std::cos(10 * kDeg);
  std::size_t best = 0, best_count = 0;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    std::size_t c = 0;
    for (const Eigen::Vector3d& d : dirs) c += dirs[i].dot(d) > cos10;
    if (c > best_count) best_count = c, best = i;
  }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& d : dirs) {
    if (dirs[best].dot(d) > cos10) sum += d;
  }
  return sum.normalized();
}

// Vehicle-to-camera from the direction of travel in the camera frame, the
// camera's x axis level: up is perpendicular to both. A camera whose x axis
// points along the travel leaves that open; it is taken upright (-y) then.
Eigen::Matrix3d MountFromTravel(const Eigen::Vector3d& forward) {
  Eigen::Vector3d up = Eigen::Vector3d::UnitX().cross(forward);
  if (up.norm() < std::sin(15 * kDeg)) {
    up = -Eigen::Vector3d::UnitY();
    up = (up - up.dot(forward) * forward).normalized();
  } else {
    up.normalize();
    if (up.y() > 0) up = -up;  // image y points down
  }
  Eigen::Matrix3d m;
  m.col(0) = forward;
  m.col(1) = up.cross(forward);
  m.col(2) = up;
  return m;
}

// The rotation R_b R_a^T against a measured one, 1/sigma per radian.
struct PairRotationCost {
  double ref[4];
  double w;
  template <typename T>
  bool operator()(const T* qa, const T* qb, T* r) const {
    const T q_ref[4] = {T(ref[0]), T(ref[1]), T(ref[2]), T(ref[3])};
    T ba[4];
    RelativeRotation(qa, qb, ba);
    RotationResidual(q_ref, ba, w, r);
    return true;
  }
};

// A rotation pulled to a prior, 1/sigma per radian.
struct RotationPriorCost {
  double prior[4];
  double w;
  template <typename T>
  bool operator()(const T* q, T* r) const {
    const T q_ref[4] = {T(prior[0]), T(prior[1]), T(prior[2]), T(prior[3])};
    RotationResidual(q_ref, q, w, r);
    return true;
  }
};

void ToArray(const Eigen::Matrix3d& r, double* q) {
  const Eigen::Quaterniond qq(r);
  q[0] = qq.w(), q[1] = qq.x(), q[2] = qq.y(), q[3] = qq.z();
}

}  // namespace

std::map<std::uint32_t, Eigen::Matrix3d> VehicleRotations(const std::vector<SequenceImage>& images,
                                                          const std::vector<PairRotation>& pairs,
                                                          const VehicleRotationOptions& options,
                                                          VehicleRotationReport* report) {
  VehicleRotationReport result;
  std::map<std::uint32_t, const SequenceImage*> by_id;
  for (const SequenceImage& im : images) by_id.emplace(im.id, &im);
  // 1. Each camera's direction of travel in its own frame.
  std::map<std::uint32_t, std::vector<Eigen::Vector3d>> travel;
  for (const PairRotation& p : pairs) {
    const auto a = by_id.find(p.a), b = by_id.find(p.b);
    if (a == by_id.end() || b == by_id.end() || a->second->camera != b->second->camera) continue;
    const int gap = b->second->index - a->second->index;
    if (gap == 0 || std::abs(gap) > options.max_gap) continue;
    // From the earlier image to the later, in the earlier one's frame: b's
    // centre in a's frame is -R^T t, a's in b's is t.
    const Eigen::Vector3d d = gap > 0 ? Eigen::Vector3d(-p.pose.rotation.transpose() * p.pose.translation)
                                      : p.pose.translation;
    travel[a->second->camera].push_back(d.normalized());
  }
  std::map<std::uint32_t, Eigen::Matrix3d> mounts;
  for (const auto& [cam, dirs] : travel) {
    result.travel_pairs[cam] = static_cast<int>(dirs.size());
    if (static_cast<int>(dirs.size()) >= options.min_travel_pairs) {
      mounts.emplace(cam, MountFromTravel(RobustMeanDirection(dirs)));
    }
  }
  result.mounts = mounts;

  // 2. The start, which is also each image's vehicle prior.
  std::map<std::uint32_t, std::array<double, 4>> q;
  for (const SequenceImage& im : images) {
    const auto m = mounts.find(im.camera);
    if (m == mounts.end()) continue;
    std::array<double, 4> p;
    ToArray(m->second * im.vehicle.transpose(), p.data());
    q.emplace(im.id, p);
  }
  // 3. Pairs and priors together.
  ceres::Problem problem;
  for (auto& [id, qi] : q) {
    problem.AddParameterBlock(qi.data(), 4, new ceres::QuaternionManifold());
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RotationPriorCost, 3, 4>(new RotationPriorCost{
                                 {qi[0], qi[1], qi[2], qi[3]}, 1.0 / (options.vehicle_sigma_deg * kDeg)}),
                             nullptr, qi.data());
  }
  for (const PairRotation& p : pairs) {
    const auto a = q.find(p.a), b = q.find(p.b);
    if (a == q.end() || b == q.end()) continue;
    const auto rotation = [](const std::array<double, 4>& v) {
      return Eigen::Quaterniond(v[0], v[1], v[2], v[3]).toRotationMatrix();
    };
    const Eigen::Matrix3d start = rotation(b->second) * rotation(a->second).transpose();
    if (Eigen::AngleAxisd(p.pose.rotation * start.transpose()).angle() > options.max_pair_deviation_deg * kDeg) {
      ++result.pairs_left_out;
      continue;
    }
    double ref[4];
    ToArray(p.pose.rotation, ref);
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PairRotationCost, 3, 4, 4>(new PairRotationCost{
                                 {ref[0], ref[1], ref[2], ref[3]}, 1.0 / (options.pair_sigma_deg * kDeg)}),
                             new ceres::CauchyLoss(3.0), a->second.data(), b->second.data());
    ++result.pairs;
  }
  ceres::Solver::Options so;
  so.logging_type = ceres::SILENT;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  if (!ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) &&
      !ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE)) {
    so.linear_solver_type = ceres::DENSE_QR;
  }
  so.max_num_iterations = 200;
  so.num_threads = std::max(1, options.threads);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  std::map<std::uint32_t, Eigen::Matrix3d> out;
  for (const auto& [id, qi] : q) out.emplace(id, Eigen::Quaterniond(qi[0], qi[1], qi[2], qi[3]).normalized().toRotationMatrix());
  if (report) *report = result;
  return out;
}

}  // namespace proca
