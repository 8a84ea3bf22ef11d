#include "mapping/gps_adjustment.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <ceres/ceres.h>

#include "core/input_error.h"
#include "core/statistics.h"
#include "geometry/reprojection_cost.h"
#include "mapping/bundle_state.h"
#include "mapping/camera_rig.h"
#include "mapping/gps_adjustment_costs.h"
#include "mapping/model_orientation.h"
#include "mapping/vehicle_rotations.h"

namespace proca {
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
                     const GpsAdjustmentOptions& options, std::map<std::uint32_t, BundlePose>* poses) {
  std::map<std::uint32_t, std::vector<TrackImage>> by_camera;
  for (const auto& [id, im] : source) by_camera[im->camera_id].push_back({im, im->pose.Center(), gps.at(im->name)});
  std::vector<SequenceImage> sequence;
  std::map<std::uint32_t, Eigen::Vector3d> centres;
  for (auto& [cam, items] : by_camera) {
    std::sort(items.begin(), items.end(), [](const TrackImage& a, const TrackImage& b) { return a.image->name < b.image->name; });
    const std::vector<Eigen::Matrix3d> vehicle = VehicleFrames(items, 2 * options.min_baseline_m);
    const std::vector<Eigen::Vector3d> smoothed =
        LocalCentres(items, Eigen::Matrix3d::Identity(), std::vector<char>(items.size(), 0), options);
    for (std::size_t i = 0; i < items.size(); ++i) {
      sequence.push_back({items[i].image->id, cam, static_cast<int>(i), vehicle[i]});
      centres.emplace(items[i].image->id, smoothed[i]);
    }
  }
  std::vector<PairRotation> pairs;
  for (const TwoViewGeometry& g : options.two_view) {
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
  vo.threads = options.threads;
  const std::map<std::uint32_t, Eigen::Matrix3d> rotations = VehicleRotations(sequence, pairs, vo);
  for (const auto& [id, r] : rotations) {
    const Eigen::Quaterniond q(r);
    const Eigen::Vector3d t = -r * centres.at(id);
    poses->at(id) = {{q.w(), q.x(), q.y(), q.z()}, {t.x(), t.y(), t.z()}};
  }
  return static_cast<int>(rotations.size());
}

// One adjustment's working state: every image's pose, the models' points,
// and which observations of each point the current round uses.
struct AdjustmentState {
  ColmapModel out;  // the models' cameras; the images and points once adjusted
  std::map<std::uint32_t, BundlePose> poses;
  std::map<std::uint32_t, const ColmapImage*> source;
  std::vector<BundlePoint> points;
  std::vector<std::vector<char>> active;  // per point, per observation

  std::optional<Eigen::Vector2d> Normalized(const PointObservation& ob) const {
    const ColmapImage& im = *source.at(ob.image_id);
    return out.cameras.at(im.camera_id).ImageToNormalized(im.points2d.at(ob.point2d_idx));
  }
  double ErrorPx(const BundlePoint& p, const PointObservation& ob) const {
    const ColmapImage& im = *source.at(ob.image_id);
    const Eigen::Vector3d x = poses.at(ob.image_id).P() * p.xyz.homogeneous();
    if (x.z() <= 1e-9) return 1e9;
    const std::optional<Eigen::Vector2d> uv = out.cameras.at(im.camera_id).Project(x);
    return uv ? (*uv - im.points2d.at(ob.point2d_idx)).norm() : 1e9;
  }
};

// The vehicle mount per image (one per physical camera: a model often holds
// both cameras of a rig) and whether the image's rotation agrees with it.
std::vector<char> MountAgreement(const std::vector<TrackImage>& items, const std::vector<Eigen::Matrix3d>& mounts,
                                 const GpsAdjustmentOptions& options, std::vector<Eigen::Matrix3d>* mount) {
  std::vector<char> agrees(items.size(), 1);
  mount->assign(items.size(), Eigen::Matrix3d::Identity());
  if (!options.vehicle_mount) return agrees;
  std::map<std::uint32_t, std::vector<std::size_t>> by_camera;
  for (std::size_t i = 0; i < items.size(); ++i) by_camera[items[i].image->camera_id].push_back(i);
  for (const auto& [cid, members] : by_camera) {
    std::vector<Eigen::Matrix3d> group;
    for (std::size_t i : members) group.push_back(mounts[i]);
    std::vector<char> group_agrees;
    const Eigen::Matrix3d m = VehicleMount(group, &group_agrees);
    for (std::size_t k = 0; k < members.size(); ++k) {
      (*mount)[members[k]] = m;
      agrees[members[k]] = group_agrees[k];
    }
  }
  return agrees;
}

// One model's images started in the ENU frame (the header's steps 1-2) and
// its points added; a model under three images or too short to orient is
// left out. `start_d` collects each started centre's distance to its GPS.
void StartModel(const ColmapModel& m, const std::map<std::string, Eigen::Vector3d>& gps,
                const GpsAdjustmentOptions& options, AdjustmentState* s, GpsAdjustmentReport* report,
                std::vector<double>* start_d) {
  if (m.images.size() < 3) {
    ++report->models_left_out;
    return;
  }
  std::vector<TrackImage> items;
  for (const auto& [id, im] : m.images) {
    const auto g = gps.find(im.name);
    if (g == gps.end()) throw InputError("GPS adjustment: image '" + im.name + "' has no GPS position");
    items.push_back({&im, im.pose.Center(), g->second});
  }
  std::sort(items.begin(), items.end(),
            [](const TrackImage& a, const TrackImage& b) { return a.image->name < b.image->name; });
  Eigen::Matrix3d r;
  try {
    r = OrientModel(items, options).toRotationMatrix();
  } catch (const InputError&) {
    ++report->models_left_out;  // too short to orient by GPS: like a model under three images
    return;
  }
  // Images whose rotation disagrees with the vehicle mount most images
  // share start from the mount and the GPS heading instead, and from
  // their smoothed GPS position.
  const std::vector<Eigen::Matrix3d> vehicle = VehicleFrames(items, 2 * options.min_baseline_m);
  std::vector<Eigen::Matrix3d> mounts;
  for (std::size_t i = 0; i < items.size(); ++i) {
    mounts.push_back(items[i].image->pose.Rotation() * r.transpose() * vehicle[i]);
  }
  std::vector<Eigen::Matrix3d> mount;
  const std::vector<char> agrees = MountAgreement(items, mounts, options, &mount);
  const std::vector<Eigen::Vector3d> centres = LocalCentres(items, r, agrees, options);
  for (std::size_t i = 0; i < items.size(); ++i) {
    const ColmapImage& im = *items[i].image;
    if (!s->source.emplace(im.id, &im).second) {
      throw InputError("GPS adjustment: image id " + std::to_string(im.id) + " is in two models");
    }
    report->mount_disagreeing += !agrees[i];
    const Eigen::Matrix3d ri = agrees[i] ? Eigen::Matrix3d(im.pose.Rotation() * r.transpose())
                                         : Eigen::Matrix3d(mount[i] * vehicle[i].transpose());
    const Eigen::Quaterniond qi(ri);
    const Eigen::Vector3d ti = -ri * centres[i];
    s->poses[im.id] = {{qi.w(), qi.x(), qi.y(), qi.z()}, {ti.x(), ti.y(), ti.z()}};
    start_d->push_back((centres[i] - items[i].gps).norm());
  }
  for (const auto& [cid, cam] : m.cameras) s->out.cameras.emplace(cid, cam);
  for (const auto& [pid, p] : m.points3d) {
    BundlePoint point{p.xyz, p.rgb, {}};
    for (const ColmapTrackElement& e : p.track) point.obs.push_back({e.image_id, e.point2d_idx});
    s->points.push_back(std::move(point));
  }
  ++report->models;
}

// Every track re-triangulated from the start poses; a track left with
// under two usable views is dropped.
void RetriangulateTracks(AdjustmentState* s) {
  std::vector<BundlePoint> kept;
  for (BundlePoint& p : s->points) {
    std::vector<Eigen::Matrix<double, 3, 4>> ps;
    std::vector<Eigen::Vector2d> xs;
    std::vector<PointObservation> obs;
    for (const PointObservation& ob : p.obs) {
      const std::optional<Eigen::Vector2d> x = s->Normalized(ob);
      if (!x) continue;
      ps.push_back(s->poses.at(ob.image_id).P());
      xs.push_back(*x);
      obs.push_back(ob);
    }
    if (obs.size() < 2 || !Triangulate(ps, xs, &p.xyz)) continue;
    p.obs = std::move(obs);
    kept.push_back(std::move(p));
  }
  s->points = std::move(kept);
}

// Which observations a round uses is decided afresh from the current
// geometry, over every observation of every track: one that the start put
// far off comes back once the poses around it have moved. A point left
// with fewer than two is triangulated again from the current poses.
void RefreshActive(AdjustmentState* s, double limit_px) {
  s->active.resize(s->points.size());
  for (std::size_t i = 0; i < s->points.size(); ++i) {
    BundlePoint& p = s->points[i];
    std::vector<char>& active = s->active[i];
    auto mark = [&] {
      active.assign(p.obs.size(), 0);
      int n = 0;
      for (std::size_t k = 0; k < p.obs.size(); ++k) {
        active[k] = s->ErrorPx(p, p.obs[k]) <= limit_px;
        n += active[k];
      }
      return n;
    };
    if (mark() >= 2) continue;
    std::vector<Eigen::Matrix<double, 3, 4>> ps;
    std::vector<Eigen::Vector2d> xs;
    for (const PointObservation& ob : p.obs) {
      ps.push_back(s->poses.at(ob.image_id).P());
      xs.push_back(*s->Normalized(ob));
    }
    Eigen::Vector3d x;
    if (Triangulate(ps, xs, &x)) {
      p.xyz = x;
      mark();
    }
  }
}

// Each camera's images in sequence (name) order, for the path prior.
std::vector<std::vector<std::uint32_t>> CameraSequences(const std::map<std::uint32_t, const ColmapImage*>& source) {
  std::map<std::uint32_t, std::vector<const ColmapImage*>> by_camera;
  for (const auto& [id, im] : source) by_camera[im->camera_id].push_back(im);
  std::vector<std::vector<std::uint32_t>> sequences;
  for (auto& [cid, ims] : by_camera) {
    std::sort(ims.begin(), ims.end(), [](const ColmapImage* a, const ColmapImage* b) { return a->name < b->name; });
    sequences.emplace_back();
    for (const ColmapImage* im : ims) sequences.back().push_back(im->id);
  }
  return sequences;
}

// The priors on the poses: GPS centres, level cameras, the rig, a smooth path.
void AddPriors(AdjustmentState* s, CameraRig* rig, const std::vector<std::vector<std::uint32_t>>& sequences,
               const std::map<std::string, Eigen::Vector3d>& gps, const GpsAdjustmentOptions& options,
               ceres::Problem* problem) {
  for (auto& [id, ps] : s->poses) {
    problem->AddParameterBlock(ps.q, 4, new ceres::QuaternionManifold());
    problem->AddParameterBlock(ps.t, 3);
    problem->AddResidualBlock(new ceres::AutoDiffCostFunction<CentrePriorCost, 3, 4, 3>(
                                  new CentrePriorCost{gps.at(s->source.at(id)->name), 1.0 / options.gps_sigma_m}),
                              nullptr, ps.q, ps.t);
    if (options.horizon_weight > 0) {
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<LevelCameraCost, 1, 4>(
                                    new LevelCameraCost{options.horizon_weight / kLevelSigmaRad}),
                                nullptr, ps.q);
    }
  }
  for (auto& [cam, rp] : rig->cameras) problem->AddParameterBlock(rp.q, 4, new ceres::QuaternionManifold());
  for (const RigLink& l : rig->links) {
    BundlePose &a = s->poses.at(l.reference), &b = s->poses.at(l.image);
    RigPose& rp = rig->cameras.at(l.camera);
    problem->AddResidualBlock(new ceres::AutoDiffCostFunction<RigOffsetCost, 3, 4, 3, 4, 3, 3>(
                                  new RigOffsetCost{1.0 / options.rig_offset_sigma_m}),
                              nullptr, a.q, a.t, b.q, b.t, rp.t);
    problem->AddResidualBlock(new ceres::AutoDiffCostFunction<RigRotationCost, 3, 4, 4, 4>(
                                  new RigRotationCost{180.0 / M_PI / options.rig_rotation_sigma_deg}),
                              nullptr, a.q, b.q, rp.q);
  }
  for (auto& [cam, rp] : rig->cameras) {
    if (options.rig_calibration.count(cam) && problem->HasParameterBlock(rp.t)) {
      problem->SetParameterBlockConstant(rp.q);
      problem->SetParameterBlockConstant(rp.t);
    }
  }
  if (options.path_sigma_m > 0) {
    for (const std::vector<std::uint32_t>& seq : sequences) {
      for (std::size_t k = 0; k + 2 < seq.size(); ++k) {
        BundlePose &a = s->poses.at(seq[k]), &b = s->poses.at(seq[k + 1]), &c = s->poses.at(seq[k + 2]);
        problem->AddResidualBlock(new ceres::AutoDiffCostFunction<SmoothPathCost, 3, 4, 3, 4, 3, 4, 3>(
                                      new SmoothPathCost{1.0 / options.path_sigma_m}),
                                  nullptr, a.q, a.t, b.q, b.t, c.q, c.t);
      }
    }
  }
}

// One round of robust bundle adjustment over the active observations, with
// a Cauchy loss of scale `loss_px`.
void AdjustRound(AdjustmentState* s, CameraRig* rig, const std::vector<std::vector<std::uint32_t>>& sequences,
                 const std::map<std::uint32_t, CameraIntrinsics>& intrinsics,
                 const std::map<std::string, Eigen::Vector3d>& gps, const GpsAdjustmentOptions& options,
                 double loss_px) {
  ceres::Problem problem;
  AddPriors(s, rig, sequences, gps, options, &problem);
  for (std::size_t i = 0; i < s->points.size(); ++i) {
    BundlePoint& p = s->points[i];
    const std::vector<char>& active = s->active[i];
    if (std::count(active.begin(), active.end(), 1) < 2) continue;
    for (std::size_t k = 0; k < p.obs.size(); ++k) {
      if (!active[k]) continue;
      const ColmapImage& im = *s->source.at(p.obs[k].image_id);
      BundlePose& ps = s->poses.at(p.obs[k].image_id);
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
  so.max_num_iterations = options.max_iterations;
  // The GPS priors decide the gauge (where the whole model sits and how it
  // is turned), a tiny share of the cost: stop on the step size, not on
  // the relative cost change, or the model stays turned as it started.
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-10;
  so.num_threads = std::max(1, options.threads);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
}

// What stays: observations within `limit_px` of the final geometry, and
// the points that keep two of them.
void KeepObservationsWithin(AdjustmentState* s, double limit_px) {
  RefreshActive(s, limit_px);
  std::vector<BundlePoint> next;
  for (std::size_t i = 0; i < s->points.size(); ++i) {
    BundlePoint p = s->points[i];
    p.obs.clear();
    for (std::size_t k = 0; k < s->points[i].obs.size(); ++k) {
      if (s->active[i][k]) p.obs.push_back(s->points[i].obs[k]);
    }
    if (p.obs.size() >= 2) next.push_back(std::move(p));
  }
  s->points = std::move(next);
}

// The adjusted model: every image, its observations of surviving points;
// the report's final statistics.
ColmapModel AdjustedModel(AdjustmentState* s, const std::map<std::string, Eigen::Vector3d>& gps,
                          GpsAdjustmentReport* report) {
  ColmapModel& out = s->out;
  for (const auto& [id, ps] : s->poses) {
    ColmapImage im = *s->source.at(id);
    im.pose = Pose(Eigen::Quaterniond(ps.q[0], ps.q[1], ps.q[2], ps.q[3]).normalized(),
                   Eigen::Vector3d(ps.t[0], ps.t[1], ps.t[2]));
    std::fill(im.point3d_ids.begin(), im.point3d_ids.end(), kNoPoint3D);
    out.images.emplace(id, std::move(im));
  }
  std::vector<double> final_d;
  for (const auto& [id, im] : out.images) final_d.push_back((im.pose.Center() - gps.at(im.name)).norm());
  double err_sum = 0;
  std::uint64_t next_id = 1;
  for (const BundlePoint& p : s->points) {
    if (!p.xyz.allFinite()) continue;
    ColmapPoint3D q;
    q.id = next_id++;
    q.xyz = p.xyz;
    q.rgb = p.rgb;
    double e = 0;
    for (const PointObservation& ob : p.obs) {
      e += s->ErrorPx(p, ob);
      q.track.push_back({ob.image_id, ob.point2d_idx});
      out.images.at(ob.image_id).point3d_ids.at(ob.point2d_idx) = q.id;
    }
    q.error = e / static_cast<double>(p.obs.size());
    err_sum += e;
    report->observations_after += static_cast<int>(p.obs.size());
    out.points3d.emplace(q.id, std::move(q));
  }
  report->points_after = static_cast<int>(out.points3d.size());
  report->final_median_m = Median(final_d);
  report->mean_error_px = report->observations_after ? err_sum / report->observations_after : 0;
  return std::move(out);
}

ColmapModel AdjustOnce(const std::vector<ColmapModel>& models, const std::map<std::string, Eigen::Vector3d>& gps,
                       const GpsAdjustmentOptions& options, Start start, GpsAdjustmentReport* report) {
  GpsAdjustmentReport summary;
  AdjustmentState s;
  std::vector<double> start_d;
  for (const ColmapModel& m : models) StartModel(m, gps, options, &s, &summary, &start_d);
  summary.images = static_cast<int>(s.poses.size());
  summary.points_before = static_cast<int>(s.points.size());
  summary.start_median_m = Median(start_d);
  if (s.poses.empty()) {
    throw InputError("GPS adjustment: no model with at least three images and GPS baselines of " +
                     std::to_string(options.min_baseline_m) + " m to orient it");
  }
  if (start == Start::kVehicle) {
    summary.vehicle_started = StartFromVehicle(s.source, s.out.cameras, gps, options, &s.poses);
  }
  CameraRig rig = options.frame_of_image.empty() ? CameraRig{}
                                                 : StartRig(s.source, options.frame_of_image, options.rig_calibration,
                                                            start == Start::kRigRestart, &s.poses);
  summary.rig_links = static_cast<int>(rig.links.size());
  RetriangulateTracks(&s);

  std::map<std::uint32_t, CameraIntrinsics> intrinsics;
  for (const auto& [cid, cam] : s.out.cameras) intrinsics.emplace(cid, CameraIntrinsics::Of(cam));
  const std::vector<std::vector<std::uint32_t>> sequences = CameraSequences(s.source);
  // Rounds of robust bundle adjustment, each narrower than the last: the
  // start can be metres off, so the first round must not treat the bulk of
  // the observations as outliers. {Cauchy scale, observations used (px)}.
  const double rounds[][2] = {{16.0, 1e8}, {4.0, 100.0}, {1.0, 12.0}, {1.0, 2 * options.max_error_px}};
  for (const auto& [loss_px, limit_px] : rounds) {
    RefreshActive(&s, limit_px);
    AdjustRound(&s, &rig, sequences, intrinsics, gps, options, loss_px);
  }
  KeepObservationsWithin(&s, options.max_error_px);
  ColmapModel out = AdjustedModel(&s, gps, &summary);
  if (report) *report = summary;
  return out;
}

}  // namespace

ColmapModel AdjustModelsToGps(const std::vector<ColmapModel>& models, const std::map<std::string, Eigen::Vector3d>& gps,
                              const GpsAdjustmentOptions& options, GpsAdjustmentReport* report) {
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
    ColmapModel m = AdjustOnce(models, gps, options, start, &r);
    ends[name] = r.final_median_m;
    if (k == 0) {
      // The rig restart only where the as-is start linked some images:
      // otherwise it would repeat it.
      if (r.rig_links > 0) starts.emplace_back(Start::kRigRestart, "rig restart");
      if (!options.two_view.empty()) starts.emplace_back(Start::kVehicle, "vehicle");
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
