#include "mapping/model_orientation.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <ceres/ceres.h>

#include "core/input_error.h"
#include "mapping/gps_adjustment_costs.h"

namespace proca {
namespace {

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

double RotationAngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a * b.transpose()).angle() * 180.0 / M_PI;
}

}  // namespace

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

// The rotation taking the model's frame into ENU (see the header, step 1).
Eigen::Quaterniond OrientModel(const std::vector<TrackImage>& items, const GpsAdjustmentOptions& options) {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> dirs;  // (model, ENU)
  for (std::size_t i = 0; i < items.size(); ++i) {
    double want = options.min_baseline_m;
    for (std::size_t j = i + 1; j < items.size() && want <= 4 * options.min_baseline_m; ++j) {
      const Eigen::Vector3d b = items[j].gps - items[i].gps, a = items[j].centre - items[i].centre;
      if (b.norm() < want) continue;
      if (a.norm() > 1e-9) dirs.emplace_back(a.normalized(), b.normalized());
      want *= 2;
    }
  }
  if (dirs.size() < 2) {
    throw InputError("GPS adjustment: a model of " + std::to_string(items.size()) + " images has no GPS baselines of " +
                     std::to_string(options.min_baseline_m) + " m to orient it");
  }
  std::vector<Eigen::Vector3d> x_axes;  // each camera's x axis in the model frame
  std::vector<Eigen::Vector3d> y_axes;  // and its y axis (image down)
  for (const TrackImage& it : items) {
    x_axes.push_back(it.image->pose.Rotation().row(0).transpose());
    y_axes.push_back(it.image->pose.Rotation().row(1).transpose());
  }
  const Eigen::Vector3d up(0, 0, 1);

  // RANSAC over single directions: the minimal rotation onto the GPS
  // direction, then the roll about it that levels the cameras best (or,
  // without the horizon prior, a second direction by Kabsch).
  auto inliers_of = [&](const Eigen::Quaterniond& q) {
    std::vector<int> in;
    for (std::size_t k = 0; k < dirs.size(); ++k) {
      if (AngleDeg(q * dirs[k].first, dirs[k].second) < 10.0) in.push_back(static_cast<int>(k));
    }
    return in;
  };
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::size_t> pick(0, dirs.size() - 1);
  Eigen::Quaterniond best = Eigen::Quaterniond::Identity();
  std::size_t best_count = 0;
  for (int iter = 0; iter < 300; ++iter) {
    const auto& [a, b] = dirs[pick(rng)];
    const Eigen::Quaterniond q0 = Eigen::Quaterniond::FromTwoVectors(a, b);
    std::vector<Eigen::Quaterniond> hypotheses;
    if (options.horizon_weight > 0) {
      // Level x axes, and upright: turning 180 degrees about the road
      // keeps the x axes level too, but puts the image y axes (down) up.
      double best_level = 1e300;
      Eigen::Quaterniond level = q0;
      for (int deg = 0; deg < 360; ++deg) {
        const Eigen::Quaterniond q = Eigen::AngleAxisd(deg * M_PI / 180.0, b) * q0;
        double s = 0, down = 0;
        for (const Eigen::Vector3d& x : x_axes) s += std::pow((q * x).dot(up), 2);
        for (const Eigen::Vector3d& y : y_axes) down += (q * y).dot(up);
        if (down < 0 && s < best_level) best_level = s, level = q;
      }
      hypotheses.push_back(level);
    } else {
      const auto& [a2, b2] = dirs[pick(rng)];
      if (AngleDeg(b, b2) < 10.0) continue;
      // Kabsch: the rotation taking a, a2 onto b, b2.
      hypotheses.emplace_back(NearestRotation(b * a.transpose() + b2 * a2.transpose()));
    }
    for (const Eigen::Quaterniond& q : hypotheses) {
      const std::size_t n = inliers_of(q).size();
      if (n > best_count) best_count = n, best = q;
    }
  }
  // Refine on the inliers, the horizon prior weighted as a whole like one
  // direction set (horizon_weight 1: equal say).
  const std::vector<int> in = inliers_of(best);
  double q[4] = {best.w(), best.x(), best.y(), best.z()};
  ceres::Problem problem;
  problem.AddParameterBlock(q, 4, new ceres::QuaternionManifold());
  const double wd = 1.0 / std::sqrt(static_cast<double>(std::max<std::size_t>(in.size(), 1)));
  for (int k : in) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DirectionCost, 3, 4>(
                                 new DirectionCost{dirs[static_cast<std::size_t>(k)].first,
                                                   dirs[static_cast<std::size_t>(k)].second, wd}),
                             nullptr, q);
  }
  if (options.horizon_weight > 0) {
    const double wh = options.horizon_weight / std::sqrt(static_cast<double>(x_axes.size()));
    for (const Eigen::Vector3d& x : x_axes) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<HorizonCost, 1, 4>(new HorizonCost{x, wh}), nullptr, q);
    }
  }
  ceres::Solver::Options so;
  so.logging_type = ceres::SILENT;
  so.linear_solver_type = ceres::DENSE_QR;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
}

// Centres from a scale and offset fitted to the GPS positions of the
// sequence neighbours (the header's step 2), after rotating by `r`.
std::vector<Eigen::Vector3d> LocalCentres(const std::vector<TrackImage>& items, const Eigen::Matrix3d& r,
                                          const std::vector<char>& usable, const GpsAdjustmentOptions& options) {
  const int n = static_cast<int>(items.size());
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) {
    std::vector<int> window;
    for (int j = std::max(0, i - options.neighbours); j <= std::min(n - 1, i + options.neighbours); ++j) {
      if (usable[static_cast<std::size_t>(j)]) window.push_back(j);
    }
    Eigen::Vector3d centre = items[static_cast<std::size_t>(i)].gps;
    if (!usable[static_cast<std::size_t>(i)]) {  // its model centre is no guide: the smoothed GPS track
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int count = 0;
      for (int j = std::max(0, i - options.neighbours); j <= std::min(n - 1, i + options.neighbours); ++j, ++count) {
        sum += items[static_cast<std::size_t>(j)].gps;
      }
      out.push_back(sum / count);
      continue;
    }
    for (int pass = 0; pass < 2 && window.size() >= 3; ++pass) {
      Eigen::Vector3d mu = Eigen::Vector3d::Zero(), mg = Eigen::Vector3d::Zero();
      for (int j : window) {
        mu += r * items[static_cast<std::size_t>(j)].centre;
        mg += items[static_cast<std::size_t>(j)].gps;
      }
      mu /= static_cast<double>(window.size());
      mg /= static_cast<double>(window.size());
      double num = 0, den = 0;
      for (int j : window) {
        const Eigen::Vector3d u = r * items[static_cast<std::size_t>(j)].centre - mu;
        num += u.dot(items[static_cast<std::size_t>(j)].gps - mg);
        den += u.squaredNorm();
      }
      if (den < 1e-12 || num <= 0) break;
      const double s = num / den;
      auto fit = [&](int j) { return Eigen::Vector3d(s * (r * items[static_cast<std::size_t>(j)].centre - mu) + mg); };
      centre = fit(i);
      // Second pass without the neighbours the fit leaves far from their GPS.
      std::vector<int> kept;
      for (int j : window) {
        if ((fit(j) - items[static_cast<std::size_t>(j)].gps).norm() < 3 * std::sqrt(3.0) * options.gps_sigma_m) {
          kept.push_back(j);
        }
      }
      if (kept.size() == window.size()) break;
      window = kept;
    }
    out.push_back(centre);
  }
  return out;
}

// Vehicle frame per image from the GPS track: x along the heading, z up.
// The heading is the principal horizontal direction of the GPS positions
// within `span_m` along the track around the image (a line fit: under half
// the error of the two end positions' difference at 2 m noise), pointing
// from the earlier positions to the later. Columns: vehicle-to-ENU.
std::vector<Eigen::Matrix3d> VehicleFrames(const std::vector<TrackImage>& items, double span_m) {
  const Eigen::Vector3d up(0, 0, 1);
  const int n = static_cast<int>(items.size());
  auto horizontal = [&](int k) { return Eigen::Vector2d(items[static_cast<std::size_t>(k)].gps.head<2>()); };
  std::vector<Eigen::Matrix3d> out;
  for (int i = 0; i < n; ++i) {
    int a = i, b = i;
    while ((horizontal(b) - horizontal(a)).norm() < span_m && (a > 0 || b < n - 1)) {
      if (a > 0) --a;
      if (b < n - 1) ++b;
    }
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int k = a; k <= b; ++k) mean += horizontal(k);
    mean /= static_cast<double>(b - a + 1);
    Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
    for (int k = a; k <= b; ++k) scatter += (horizontal(k) - mean) * (horizontal(k) - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter);
    Eigen::Vector2d d = eig.eigenvectors().col(1);  // the larger eigenvalue's
    if (d.dot(horizontal(b) - horizontal(a)) < 0) d = -d;
    const Eigen::Vector3d h = b > a && d.allFinite() ? Eigen::Vector3d(d.x(), d.y(), 0).normalized()
                                                      : Eigen::Vector3d::UnitX();
    Eigen::Matrix3d v;
    v.col(0) = h;
    v.col(1) = up.cross(h);
    v.col(2) = up;
    out.push_back(v);
  }
  return out;
}

// The cameras' mount on the vehicle (vehicle-to-camera), as most images of
// the model agree on it: the mapper's rotations are right on most of a
// sequence and wrong where it mistook sideways travel for a turn.
// `agrees[i]` says whether image i's rotation is within 10 degrees of it.
Eigen::Matrix3d VehicleMount(const std::vector<Eigen::Matrix3d>& mounts, std::vector<char>* agrees) {
  std::size_t best = 0, best_count = 0;
  for (std::size_t i = 0; i < mounts.size(); ++i) {
    std::size_t c = 0;
    for (const Eigen::Matrix3d& m : mounts) c += RotationAngleDeg(mounts[i], m) < 5.0;
    if (c > best_count) best_count = c, best = i;
  }
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (const Eigen::Matrix3d& m : mounts) {
    if (RotationAngleDeg(mounts[best], m) < 5.0) sum += m;
  }
  const Eigen::Matrix3d mount = NearestRotation(sum);  // the chordal mean
  agrees->clear();
  for (const Eigen::Matrix3d& m : mounts) agrees->push_back(RotationAngleDeg(mount, m) < 10.0);
  return mount;
}

}  // namespace proca
