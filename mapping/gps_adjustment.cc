#include "mapping/gps_adjustment.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <random>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Geometry>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "core/input_error.h"
#include "core/statistics.h"
#include "geometry/reprojection_cost.h"
#include "mapping/rotation_residual.h"
#include "mapping/vehicle_rotations.h"

namespace proca {
namespace {

// The rotation closest to m in the Frobenius norm (U diag(1, 1, ±1) V^T):
// serves Kabsch alignment and the chordal mean of rotations alike.
Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

// r = w (R a - b): a model direction rotated onto its GPS direction.
struct DirectionCost {
  Eigen::Vector3d a, b;
  double w;
  template <typename T>
  bool operator()(const T* q, T* r) const {
    const T x[3] = {T(a.x()), T(a.y()), T(a.z())};
    T y[3];
    ceres::UnitQuaternionRotatePoint(q, x, y);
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
    const T v[3] = {T(x.x()), T(x.y()), T(x.z())};
    T y[3];
    ceres::UnitQuaternionRotatePoint(q, v, y);
    r[0] = T(w) * y[2];
    return true;
  }
};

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

struct Item {  // one image of one model, in sequence order
  const ColmapImage* image;
  Eigen::Vector3d centre;  // in the model's frame
  Eigen::Vector3d gps;
};

// The rotation taking the model's frame into ENU (see the header, step 1).
Eigen::Quaterniond OrientModel(const std::vector<Item>& items, const GpsAdjustmentOptions& o) {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> dirs;  // (model, ENU)
  for (std::size_t i = 0; i < items.size(); ++i) {
    double want = o.min_baseline_m;
    for (std::size_t j = i + 1; j < items.size() && want <= 4 * o.min_baseline_m; ++j) {
      const Eigen::Vector3d b = items[j].gps - items[i].gps, a = items[j].centre - items[i].centre;
      if (b.norm() < want) continue;
      if (a.norm() > 1e-9) dirs.emplace_back(a.normalized(), b.normalized());
      want *= 2;
    }
  }
  if (dirs.size() < 2) {
    throw InputError("GPS adjustment: a model of " + std::to_string(items.size()) +
                     " images has no GPS baselines of " + std::to_string(o.min_baseline_m) + " m to orient it");
  }
  std::vector<Eigen::Vector3d> x_axes;  // each camera's x axis in the model frame
  std::vector<Eigen::Vector3d> y_axes;  // and its y axis (image down)
  for (const Item& it : items) {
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
    if (o.horizon_weight > 0) {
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
  if (o.horizon_weight > 0) {
    const double wh = o.horizon_weight / std::sqrt(static_cast<double>(x_axes.size()));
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
std::vector<Eigen::Vector3d> LocalCentres(const std::vector<Item>& items, const Eigen::Matrix3d& r,
                                          const std::vector<char>& usable, const GpsAdjustmentOptions& o) {
  const int n = static_cast<int>(items.size());
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) {
    std::vector<int> window;
    for (int j = std::max(0, i - o.neighbours); j <= std::min(n - 1, i + o.neighbours); ++j) {
      if (usable[static_cast<std::size_t>(j)]) window.push_back(j);
    }
    Eigen::Vector3d centre = items[static_cast<std::size_t>(i)].gps;
    if (!usable[static_cast<std::size_t>(i)]) {  // its model centre is no guide: the smoothed GPS track
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int count = 0;
      for (int j = std::max(0, i - o.neighbours); j <= std::min(n - 1, i + o.neighbours); ++j, ++count) {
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
        if ((fit(j) - items[static_cast<std::size_t>(j)].gps).norm() < 3 * std::sqrt(3.0) * o.gps_sigma_m) kept.push_back(j);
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
std::vector<Eigen::Matrix3d> VehicleFrames(const std::vector<Item>& items, double span_m) {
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

double RotationAngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a * b.transpose()).angle() * 180.0 / M_PI;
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

struct Observation {
  std::uint32_t image_id;
  std::uint32_t point2d_idx;
};

struct PointState {
  Eigen::Vector3d xyz;
  std::array<std::uint8_t, 3> rgb;
  std::vector<Observation> obs;
};

struct PoseState {
  double q[4];
  double t[3];
  Eigen::Matrix<double, 3, 4> P() const {
    const Eigen::Quaterniond qq(q[0], q[1], q[2], q[3]);
    Eigen::Matrix<double, 3, 4> m;
    m.leftCols<3>() = qq.normalized().toRotationMatrix();
    m.col(3) = Eigen::Vector3d(t[0], t[1], t[2]);
    return m;
  }
  Eigen::Vector3d Centre() const {
    const Eigen::Matrix<double, 3, 4> m = P();
    return -m.leftCols<3>().transpose() * m.col(3);
  }
  Pose ToPose() const {
    return Pose(Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized(), Eigen::Vector3d(t[0], t[1], t[2]));
  }
};

// The rig's reference camera: the lowest camera id among frames (key ->
// camera -> anything) that hold two cameras.
template <typename V>
std::uint32_t ReferenceCamera(const std::map<std::string, std::map<std::uint32_t, V>>& frames) {
  std::uint32_t reference = std::numeric_limits<std::uint32_t>::max();
  for (const auto& [key, cams] : frames) {
    if (cams.size() >= 2) reference = std::min(reference, cams.begin()->first);
  }
  return reference;
}

// A rigid rig: per frame, the reference camera's image (the lowest camera
// id among frames holding two cameras) and the others', and per other camera
// its pose relative to the reference camera.
struct RigLink {
  std::uint32_t reference, image, camera;
};
struct RigPose {
  double q[4];
  double t[3];  // the offset R_a (C_b - C_a)
};
struct Rig {
  std::vector<RigLink> links;
  std::map<std::uint32_t, RigPose> cameras;
};

// The rig of `frame_of_image`: its links, its relative poses (`calibration`
// where given, else MeasureRig on the start poses) and, with `restart`,
// every linked image restarted from its frame's reference image.
Rig StartRig(const std::map<std::uint32_t, const ColmapImage*>& source,
             const std::map<std::string, std::string>& frame_of_image,
             const std::map<std::uint32_t, Pose>& calibration, bool restart,
             std::map<std::uint32_t, PoseState>* poses) {
  std::map<std::string, std::map<std::uint32_t, std::uint32_t>> frames;  // key -> camera -> image
  std::vector<RigImage> images;
  for (const auto& [id, im] : source) {
    const auto f = frame_of_image.find(im->name);
    if (f == frame_of_image.end()) continue;
    frames[f->second][im->camera_id] = id;
    images.push_back({f->second, im->camera_id, poses->at(id).ToPose()});
  }
  std::map<std::uint32_t, Pose> measured = MeasureRig(images);
  for (const auto& [cam, pose] : calibration) {
    if (measured.count(cam)) measured.at(cam) = pose;
  }
  // The links: every image of a non-reference camera to its frame's
  // reference image.
  const std::uint32_t reference = ReferenceCamera(frames);
  Rig rig;
  for (const auto& [key, cams] : frames) {
    const auto ref = cams.find(reference);
    if (ref == cams.end()) continue;
    for (const auto& [cam, id] : cams) {
      if (cam != reference) rig.links.push_back({ref->second, id, cam});
    }
  }
  for (const auto& [cam, pose] : measured) {
    const Eigen::Quaterniond& qr = pose.Quaternion();
    const Eigen::Vector3d offset = -(qr.conjugate() * pose.Translation());  // b's centre in a's frame
    rig.cameras.emplace(cam, RigPose{{qr.w(), qr.x(), qr.y(), qr.z()}, {offset.x(), offset.y(), offset.z()}});
  }
  // With `restart`, every linked image restarts from its frame's reference
  // image and the rig: a camera whose part of the model is turned or
  // scattered gets the other's track.
  if (!restart) return rig;
  for (const RigLink& l : rig.links) {
    const Pose pa = poses->at(l.reference).ToPose();
    const Pose& rel = measured.at(l.camera);
    const Eigen::Quaterniond qb = (rel.Quaternion() * pa.Quaternion()).normalized();
    const Eigen::Vector3d tb = rel.Quaternion() * pa.Translation() + rel.Translation();
    poses->at(l.image) = {{qb.w(), qb.x(), qb.y(), qb.z()}, {tb.x(), tb.y(), tb.z()}};
  }
  return rig;
}

}  // namespace

std::map<std::uint32_t, Pose> MeasureRig(const std::vector<RigImage>& images) {
  std::map<std::string, std::map<std::uint32_t, const Pose*>> frames;
  for (const RigImage& im : images) frames[im.frame][im.camera] = &im.pose;
  const std::uint32_t reference = ReferenceCamera(frames);
  std::map<std::uint32_t, Eigen::Matrix3d> sums;
  std::map<std::uint32_t, std::array<std::vector<double>, 3>> offsets;
  for (const auto& [key, cams] : frames) {
    const auto ref = cams.find(reference);
    if (ref == cams.end()) continue;
    const Pose& a = *ref->second;
    for (const auto& [cam, b] : cams) {
      if (cam == reference) continue;
      auto [it, fresh] = sums.emplace(cam, Eigen::Matrix3d::Zero());
      it->second += b->Rotation() * a.Rotation().transpose();
      const Eigen::Vector3d seen = a.Rotation() * (b->Center() - a.Center());
      for (int k = 0; k < 3; ++k) offsets[cam][k].push_back(seen[k]);
    }
  }
  std::map<std::uint32_t, Pose> out;
  for (const auto& [cam, sum] : sums) {
    const Eigen::Matrix3d r = NearestRotation(sum);
    const auto& o = offsets.at(cam);
    const Eigen::Vector3d offset(Median(o[0]), Median(o[1]), Median(o[2]));
    out.emplace(cam, Pose(Eigen::Quaterniond(r), -r * offset));  // x_b = R x_a + t, b's centre at `offset`
  }
  return out;
}

namespace {

// Linear triangulation from normalized image points; false if any view has
// the point at or behind it.
bool Triangulate(const std::vector<Eigen::Matrix<double, 3, 4>>& ps, const std::vector<Eigen::Vector2d>& xs,
                 Eigen::Vector3d* out) {
  Eigen::MatrixXd a(2 * ps.size(), 4);
  for (std::size_t k = 0; k < ps.size(); ++k) {
    a.row(2 * k) = xs[k].x() * ps[k].row(2) - ps[k].row(0);
    a.row(2 * k + 1) = xs[k].y() * ps[k].row(2) - ps[k].row(1);
  }
  const Eigen::Vector4d h = Eigen::JacobiSVD<Eigen::MatrixXd>(a, Eigen::ComputeFullV).matrixV().col(3);
  if (std::abs(h[3]) < 1e-12) return false;
  *out = h.head<3>() / h[3];
  for (const auto& p : ps) {
    if ((p.leftCols<3>() * *out + p.col(3)).z() <= 1e-6) return false;
  }
  return true;
}

// Where the bundle adjustment starts (AdjustModelsToGps tries several).
enum class Start {
  kAsIs,        // the mapper's rotations, except where they disagree with the vehicle mount
  kRigRestart,  // as is, then every linked image from its frame's reference image and the rig
  kVehicle,     // rotations from the two-view geometries and the GPS heading (vehicle_rotations.h)
};

// The vehicle start: every image of a camera with a mount at its rotation
// from VehicleRotations and at its smoothed GPS position. Returns how many
// images it moved.
int StartFromVehicle(const std::map<std::uint32_t, const ColmapImage*>& source,
                     const std::map<std::uint32_t, Camera>& cameras, const std::map<std::string, Eigen::Vector3d>& gps,
                     const GpsAdjustmentOptions& o, std::map<std::uint32_t, PoseState>* poses) {
  std::map<std::uint32_t, std::vector<Item>> by_camera;
  for (const auto& [id, im] : source) by_camera[im->camera_id].push_back({im, im->pose.Center(), gps.at(im->name)});
  std::vector<SequenceImage> sequence;
  std::map<std::uint32_t, Eigen::Vector3d> centres;
  for (auto& [cam, items] : by_camera) {
    std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.image->name < b.image->name; });
    const std::vector<Eigen::Matrix3d> vehicle = VehicleFrames(items, 2 * o.min_baseline_m);
    const std::vector<Eigen::Vector3d> smoothed =
        LocalCentres(items, Eigen::Matrix3d::Identity(), std::vector<char>(items.size(), 0), o);
    for (std::size_t i = 0; i < items.size(); ++i) {
      sequence.push_back({items[i].image->id, cam, static_cast<int>(i), vehicle[i]});
      centres.emplace(items[i].image->id, smoothed[i]);
    }
  }
  std::vector<PairRotation> pairs;
  for (const TwoViewGeometry& g : o.two_view) {
    if (g.config != static_cast<int>(TwoViewConfig::kCalibrated)) continue;
    const auto a = source.find(g.image_id1), b = source.find(g.image_id2);
    if (a == source.end() || b == source.end()) continue;
    const Camera &ca = cameras.at(a->second->camera_id), &cb = cameras.at(b->second->camera_id);
    std::vector<Eigen::Vector2d> x1, x2;
    for (const auto& [i1, i2] : g.matches) {
      if (i1 >= a->second->points2d.size() || i2 >= b->second->points2d.size()) continue;
      const std::optional<Eigen::Vector2d> n1 = ca.ImageToNormalized(a->second->points2d[i1]);
      const std::optional<Eigen::Vector2d> n2 = cb.ImageToNormalized(b->second->points2d[i2]);
      if (!n1 || !n2) continue;
      x1.push_back(*n1);
      x2.push_back(*n2);
    }
    if (const std::optional<RelativePose> rel = RelativePoseFromEssential(g.essential, x1, x2)) {
      pairs.push_back({g.image_id1, g.image_id2, *rel});
    }
  }
  VehicleRotationOptions vo;
  vo.threads = o.threads;
  const std::map<std::uint32_t, Eigen::Matrix3d> rotations = VehicleRotations(sequence, pairs, vo);
  for (const auto& [id, r] : rotations) {
    const Eigen::Quaterniond q(r);
    const Eigen::Vector3d t = -r * centres.at(id);
    poses->at(id) = {{q.w(), q.x(), q.y(), q.z()}, {t.x(), t.y(), t.z()}};
  }
  return static_cast<int>(rotations.size());
}

ColmapModel AdjustOnce(const std::vector<ColmapModel>& models, const std::map<std::string, Eigen::Vector3d>& gps,
                       const GpsAdjustmentOptions& o, Start start, GpsAdjustmentReport* report) {
  GpsAdjustmentReport rep;
  ColmapModel out;
  std::map<std::uint32_t, PoseState> poses;
  std::map<std::uint32_t, const ColmapImage*> source;
  std::vector<PointState> points;
  std::vector<double> start_d;
  for (const ColmapModel& m : models) {
    if (m.images.size() < 3) {
      ++rep.models_left_out;
      continue;
    }
    std::vector<Item> items;
    for (const auto& [id, im] : m.images) {
      const auto g = gps.find(im.name);
      if (g == gps.end()) throw InputError("GPS adjustment: image '" + im.name + "' has no GPS position");
      items.push_back({&im, im.pose.Center(), g->second});
    }
    std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.image->name < b.image->name; });
    Eigen::Matrix3d r;
    try {
      r = OrientModel(items, o).toRotationMatrix();
    } catch (const InputError&) {
      ++rep.models_left_out;  // too short to orient by GPS: like a model under three images
      continue;
    }
    // Images whose rotation disagrees with the vehicle mount most images
    // share start from the mount and the GPS heading instead, and from
    // their smoothed GPS position.
    const std::vector<Eigen::Matrix3d> vehicle = VehicleFrames(items, 2 * o.min_baseline_m);
    std::vector<Eigen::Matrix3d> mounts;
    for (std::size_t i = 0; i < items.size(); ++i) mounts.push_back(items[i].image->pose.Rotation() * r.transpose() * vehicle[i]);
    // One mount per physical camera: a model often holds both cameras of a rig.
    std::vector<char> agrees(items.size(), 1);
    std::vector<Eigen::Matrix3d> mount(items.size(), Eigen::Matrix3d::Identity());
    if (o.vehicle_mount) {
      std::map<std::uint32_t, std::vector<std::size_t>> by_camera;
      for (std::size_t i = 0; i < items.size(); ++i) by_camera[items[i].image->camera_id].push_back(i);
      for (const auto& [cid, members] : by_camera) {
        std::vector<Eigen::Matrix3d> group;
        for (std::size_t i : members) group.push_back(mounts[i]);
        std::vector<char> group_agrees;
        const Eigen::Matrix3d m = VehicleMount(group, &group_agrees);
        for (std::size_t k = 0; k < members.size(); ++k) {
          mount[members[k]] = m;
          agrees[members[k]] = group_agrees[k];
        }
      }
    }
    const std::vector<Eigen::Vector3d> centres = LocalCentres(items, r, agrees, o);
    for (std::size_t i = 0; i < items.size(); ++i) {
      const ColmapImage& im = *items[i].image;
      if (!source.emplace(im.id, &im).second) {
        throw InputError("GPS adjustment: image id " + std::to_string(im.id) + " is in two models");
      }
      rep.mount_disagreeing += !agrees[i];
      const Eigen::Matrix3d ri = agrees[i] ? Eigen::Matrix3d(im.pose.Rotation() * r.transpose())
                                           : Eigen::Matrix3d(mount[i] * vehicle[i].transpose());
      const Eigen::Quaterniond qi(ri);
      const Eigen::Vector3d ti = -ri * centres[i];
      poses[im.id] = {{qi.w(), qi.x(), qi.y(), qi.z()}, {ti.x(), ti.y(), ti.z()}};
      start_d.push_back((centres[i] - items[i].gps).norm());
    }
    for (const auto& [cid, cam] : m.cameras) out.cameras.emplace(cid, cam);
    for (const auto& [pid, p] : m.points3d) {
      PointState s{p.xyz, p.rgb, {}};
      for (const ColmapTrackElement& e : p.track) s.obs.push_back({e.image_id, e.point2d_idx});
      points.push_back(std::move(s));
    }
    ++rep.models;
  }
  rep.images = static_cast<int>(poses.size());
  rep.points_before = static_cast<int>(points.size());
  rep.start_median_m = Median(start_d);
  if (poses.empty()) {
    throw InputError("GPS adjustment: no model with at least three images and GPS baselines of " +
                     std::to_string(o.min_baseline_m) + " m to orient it");
  }

  if (start == Start::kVehicle) rep.vehicle_started = StartFromVehicle(source, out.cameras, gps, o, &poses);
  Rig rig = o.frame_of_image.empty()
                ? Rig{}
                : StartRig(source, o.frame_of_image, o.rig_calibration, start == Start::kRigRestart, &poses);
  rep.rig_links = static_cast<int>(rig.links.size());

  auto normalized = [&](const Observation& ob) -> std::optional<Eigen::Vector2d> {
    const ColmapImage& im = *source.at(ob.image_id);
    return out.cameras.at(im.camera_id).ImageToNormalized(im.points2d.at(ob.point2d_idx));
  };
  // Re-triangulate every track from the new poses.
  std::vector<PointState> kept;
  for (PointState& p : points) {
    std::vector<Eigen::Matrix<double, 3, 4>> ps;
    std::vector<Eigen::Vector2d> xs;
    std::vector<Observation> obs;
    for (const Observation& ob : p.obs) {
      const std::optional<Eigen::Vector2d> x = normalized(ob);
      if (!x) continue;
      ps.push_back(poses.at(ob.image_id).P());
      xs.push_back(*x);
      obs.push_back(ob);
    }
    if (obs.size() < 2 || !Triangulate(ps, xs, &p.xyz)) continue;
    p.obs = std::move(obs);
    kept.push_back(std::move(p));
  }
  points = std::move(kept);

  std::map<std::uint32_t, CameraIntrinsics> intrinsics;
  for (const auto& [cid, cam] : out.cameras) intrinsics.emplace(cid, CameraIntrinsics::Of(cam));
  auto error_px = [&](const PointState& p, const Observation& ob) {
    const ColmapImage& im = *source.at(ob.image_id);
    const Eigen::Vector3d x = poses.at(ob.image_id).P() * p.xyz.homogeneous();
    if (x.z() <= 1e-9) return 1e9;
    const std::optional<Eigen::Vector2d> uv = out.cameras.at(im.camera_id).Project(x);
    return uv ? (*uv - im.points2d.at(ob.point2d_idx)).norm() : 1e9;
  };
  // Which observations a round uses is decided afresh from the current
  // geometry, over every observation of every track: one that the start put
  // far off comes back once the poses around it have moved. A point left
  // with fewer than two is triangulated again from the current poses.
  std::vector<std::vector<char>> active(points.size());
  auto refresh = [&](double limit) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      PointState& p = points[i];
      auto mark = [&] {
        active[i].assign(p.obs.size(), 0);
        int n = 0;
        for (std::size_t k = 0; k < p.obs.size(); ++k) {
          active[i][k] = error_px(p, p.obs[k]) <= limit;
          n += active[i][k];
        }
        return n;
      };
      if (mark() >= 2) continue;
      std::vector<Eigen::Matrix<double, 3, 4>> ps;
      std::vector<Eigen::Vector2d> xs;
      for (const Observation& ob : p.obs) {
        ps.push_back(poses.at(ob.image_id).P());
        xs.push_back(*normalized(ob));
      }
      Eigen::Vector3d x;
      if (Triangulate(ps, xs, &x)) {
        p.xyz = x;
        mark();
      }
    }
  };
  // Each camera's images in sequence (name) order, for the path prior.
  std::vector<std::vector<std::uint32_t>> sequences;
  {
    std::map<std::uint32_t, std::vector<const ColmapImage*>> by_camera;
    for (const auto& [id, im] : source) by_camera[im->camera_id].push_back(im);
    for (auto& [cid, ims] : by_camera) {
      std::sort(ims.begin(), ims.end(), [](const ColmapImage* a, const ColmapImage* b) { return a->name < b->name; });
      sequences.emplace_back();
      for (const ColmapImage* im : ims) sequences.back().push_back(im->id);
    }
  }
  // Rounds of robust bundle adjustment, each narrower than the last: the
  // start can be metres off, so the first round must not treat the bulk of
  // the observations as outliers. {Cauchy scale, observations used (px)}.
  const double rounds[][2] = {{16.0, 1e8}, {4.0, 100.0}, {1.0, 12.0}, {1.0, 2 * o.max_error_px}};
  for (const auto& [loss_px, limit_px] : rounds) {
    refresh(limit_px);
    ceres::Problem problem;
    for (auto& [id, ps] : poses) {
      problem.AddParameterBlock(ps.q, 4, new ceres::QuaternionManifold());
      problem.AddParameterBlock(ps.t, 3);
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<CentrePriorCost, 3, 4, 3>(
                                   new CentrePriorCost{gps.at(source.at(id)->name), 1.0 / o.gps_sigma_m}),
                               nullptr, ps.q, ps.t);
      if (o.horizon_weight > 0) {
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<LevelCameraCost, 1, 4>(
                                     new LevelCameraCost{o.horizon_weight / kLevelSigmaRad}),
                                 nullptr, ps.q);
      }
    }
    for (auto& [cam, rp] : rig.cameras) problem.AddParameterBlock(rp.q, 4, new ceres::QuaternionManifold());
    for (const RigLink& l : rig.links) {
      PoseState &a = poses.at(l.reference), &b = poses.at(l.image);
      RigPose& rp = rig.cameras.at(l.camera);
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RigOffsetCost, 3, 4, 3, 4, 3, 3>(
                                   new RigOffsetCost{1.0 / o.rig_offset_sigma_m}),
                               nullptr, a.q, a.t, b.q, b.t, rp.t);
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RigRotationCost, 3, 4, 4, 4>(
                                   new RigRotationCost{180.0 / M_PI / o.rig_rotation_sigma_deg}),
                               nullptr, a.q, b.q, rp.q);
    }
    for (auto& [cam, rp] : rig.cameras) {
      if (o.rig_calibration.count(cam) && problem.HasParameterBlock(rp.t)) {
        problem.SetParameterBlockConstant(rp.q);
        problem.SetParameterBlockConstant(rp.t);
      }
    }
    if (o.path_sigma_m > 0) {
      for (const std::vector<std::uint32_t>& seq : sequences) {
        for (std::size_t k = 0; k + 2 < seq.size(); ++k) {
          PoseState &a = poses.at(seq[k]), &b = poses.at(seq[k + 1]), &c = poses.at(seq[k + 2]);
          problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SmoothPathCost, 3, 4, 3, 4, 3, 4, 3>(
                                       new SmoothPathCost{1.0 / o.path_sigma_m}),
                                   nullptr, a.q, a.t, b.q, b.t, c.q, c.t);
        }
      }
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
      PointState& p = points[i];
      if (std::count(active[i].begin(), active[i].end(), 1) < 2) continue;
      for (std::size_t k = 0; k < p.obs.size(); ++k) {
        if (!active[i][k]) continue;
        const ColmapImage& im = *source.at(p.obs[k].image_id);
        PoseState& ps = poses.at(p.obs[k].image_id);
        problem.AddResidualBlock(
            ReprojectionCost::Create(intrinsics.at(im.camera_id), im.points2d.at(p.obs[k].point2d_idx)),
            new ceres::CauchyLoss(loss_px), ps.q, ps.t, p.xyz.data());
      }
    }
    ceres::Solver::Options so;
    so.logging_type = ceres::SILENT;
    so.linear_solver_type = ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)
                                ? ceres::SPARSE_SCHUR
                                : ceres::DENSE_SCHUR;
    so.max_num_iterations = o.max_iterations;
    // The GPS priors decide the gauge (where the whole model sits and how it
    // is turned), a tiny share of the cost: stop on the step size, not on
    // the relative cost change, or the model stays turned as it started.
    so.function_tolerance = 1e-12;
    so.parameter_tolerance = 1e-10;
    so.num_threads = std::max(1, o.threads);
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
  }
  // What stays: observations within max_error_px of the final geometry.
  refresh(o.max_error_px);
  {
    std::vector<PointState> next;
    for (std::size_t i = 0; i < points.size(); ++i) {
      PointState p = points[i];
      p.obs.clear();
      for (std::size_t k = 0; k < points[i].obs.size(); ++k) {
        if (active[i][k]) p.obs.push_back(points[i].obs[k]);
      }
      if (p.obs.size() >= 2) next.push_back(std::move(p));
    }
    points = std::move(next);
  }

  // The adjusted model: every image, its observations of surviving points.
  for (const auto& [id, ps] : poses) {
    ColmapImage im = *source.at(id);
    im.pose = Pose(Eigen::Quaterniond(ps.q[0], ps.q[1], ps.q[2], ps.q[3]).normalized(),
                   Eigen::Vector3d(ps.t[0], ps.t[1], ps.t[2]));
    std::fill(im.point3d_ids.begin(), im.point3d_ids.end(), kNoPoint3D);
    out.images.emplace(id, std::move(im));
  }
  std::vector<double> final_d;
  for (const auto& [id, im] : out.images) final_d.push_back((im.pose.Center() - gps.at(im.name)).norm());
  double err_sum = 0;
  std::uint64_t next_id = 1;
  for (const PointState& p : points) {
    if (!p.xyz.allFinite()) continue;
    ColmapPoint3D q;
    q.id = next_id++;
    q.xyz = p.xyz;
    q.rgb = p.rgb;
    double e = 0;
    for (const Observation& ob : p.obs) {
      e += error_px(p, ob);
      q.track.push_back({ob.image_id, ob.point2d_idx});
      out.images.at(ob.image_id).point3d_ids.at(ob.point2d_idx) = q.id;
    }
    q.error = e / static_cast<double>(p.obs.size());
    err_sum += e;
    rep.observations_after += static_cast<int>(p.obs.size());
    out.points3d.emplace(q.id, std::move(q));
  }
  rep.points_after = static_cast<int>(out.points3d.size());
  rep.final_median_m = Median(final_d);
  rep.mean_error_px = rep.observations_after ? err_sum / rep.observations_after : 0;
  if (report) *report = rep;
  return out;
}

}  // namespace

ColmapModel AdjustModelsToGps(const std::vector<ColmapModel>& models, const std::map<std::string, Eigen::Vector3d>& gps,
                              const GpsAdjustmentOptions& o, GpsAdjustmentReport* report) {
  // Which start leads to the truth is not known beforehand: with a rig, a
  // camera whose part of the model is turned must restart from the other,
  // while restarting a sound camera from a bent one ruins both; where the
  // mapper spun its models only the vehicle start recovers, where it did
  // well its own poses beat the GPS heading. Every start that applies is
  // adjusted and the one ending nearest the GPS positions kept (on the
  // `small` slices 10 and 20 that was also the one nearest the truth, by
  // 1 and 3 m; on slice 4 the two ended equally near).
  std::vector<std::pair<Start, std::string>> starts = {{Start::kAsIs, "as is"}};
  ColmapModel best;
  GpsAdjustmentReport best_report;
  std::map<std::string, double> ends;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const auto [start, name] = starts[k];
    GpsAdjustmentReport r;
    ColmapModel m = AdjustOnce(models, gps, o, start, &r);
    ends[name] = r.final_median_m;
    if (k == 0) {
      // The rig restart only where the as-is start linked some images:
      // otherwise it would repeat it.
      if (r.rig_links > 0) starts.emplace_back(Start::kRigRestart, "rig restart");
      if (!o.two_view.empty()) starts.emplace_back(Start::kVehicle, "vehicle");
    }
    if (ends.size() == 1 || r.final_median_m < best_report.final_median_m) {
      best = std::move(m);
      best_report = r;
      best_report.start = name;
    }
  }
  best_report.final_median_by_start_m = ends;
  if (report) *report = best_report;
  return best;
}

}  // namespace proca
