#include "mapping/gps_adjustment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "core/input_error.h"

namespace proca {
namespace {

// A street with a 90-degree bend: 40 frames 1 m apart along x, a quarter
// circle of radius 15 m, 30 frames along y; one level camera per frame
// looking left at a wall 8 m away. The "mapper model" is the truth under a
// similarity with scale 0.05 and a rotation that includes roll, as an
// incremental reconstruction comes out before any alignment.
struct Street {
  std::vector<Pose> truth;  // world-to-camera, ENU
  ColmapModel model;
  std::map<std::string, Eigen::Vector3d> gps;
  // With a rig: the right-looking camera's images (ids 1001...), their
  // truth, and every image's frame key.
  std::map<std::uint32_t, Pose> right_truth;
  std::map<std::string, std::string> frames;
};

// The mapper's failure on the synthetic street, after the bend: `shrink` < 1
// makes the model's camera steps that much shorter, `pan_deg` turns each
// camera that much more about its vertical axis than the one before (the
// sideways travel mistaken for a pan), while the image observations stay
// those of the true street.
struct Drift {
  double shrink = 1.0;
  double pan_deg = 0.0;
  double path_sigma_m = 0.0;  // the adjustment's smooth-path prior (0: off)
  // A second camera on the vehicle, looking right at its own wall, 0.5 m
  // ahead of the first: its part of the mapper model scattered by this much
  // (m, per axis) — the mapper's broken half of a two-camera model.
  bool rig = false;
  double right_scatter_m = 0.0;
};

Street MakeStreet(double gps_sigma, unsigned seed, Drift drift = {}) {
  std::mt19937 rng(seed);
  std::vector<Eigen::Vector3d> centres, headings;
  for (int i = 0; i < 40; ++i) centres.emplace_back(i, 0, 2), headings.emplace_back(1, 0, 0);
  for (int i = 1; i <= 23; ++i) {
    const double a = i * (M_PI / 2) / 24;  // about 1 m steps on the arc
    centres.emplace_back(39 + 15 * std::sin(a), 15 - 15 * std::cos(a), 2);
    headings.emplace_back(std::cos(a), std::sin(a), 0);
  }
  for (int i = 0; i < 30; ++i) centres.emplace_back(54, 15 + i, 2), headings.emplace_back(0, 1, 0);
  const Eigen::Vector3d up(0, 0, 1);
  const Camera camera(CameraModel::kPinhole, 512, 384, {430, 430, 256, 192});

  Street s;
  const Eigen::Matrix3d rm = (Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized())).toRotationMatrix();
  const double scale = 0.05;
  const Eigen::Vector3d tm(3, -1, 0.5);
  auto to_model = [&](const Eigen::Vector3d& x) { return Eigen::Vector3d(scale * rm * x + tm); };
  s.model.cameras.emplace(1, camera);
  std::normal_distribution<double> gps_noise(0, gps_sigma), px_noise(0, 0.3);
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const Eigen::Vector3d z = up.cross(headings[i]), y = -up, x = y.cross(z);
    Eigen::Matrix3d r;
    r << x.transpose(), y.transpose(), z.transpose();
    s.truth.push_back(Pose::FromCenter(Eigen::Quaterniond(r), centres[i]));
    ColmapImage im;
    im.id = static_cast<std::uint32_t>(i + 1);
    im.camera_id = 1;
    char name[32];
    std::snprintf(name, sizeof(name), "img_%05zu.png", i);
    im.name = name;
    const std::size_t bend_end = 63;
    const Eigen::Vector3d drifted =
        i <= bend_end ? centres[i]
                      : Eigen::Vector3d(centres[bend_end] + drift.shrink * (centres[i] - centres[bend_end]));
    const double pan = i <= bend_end ? 0.0 : drift.pan_deg * static_cast<double>(i - bend_end) * M_PI / 180;
    const Eigen::Matrix3d panned = Eigen::AngleAxisd(pan, Eigen::Vector3d::UnitY()).toRotationMatrix() * r;
    im.pose = Pose::FromCenter(Eigen::Quaterniond(panned * rm.transpose()), to_model(drifted));
    s.model.images.emplace(im.id, im);
    s.gps[im.name] = centres[i] + Eigen::Vector3d(gps_noise(rng), gps_noise(rng), gps_noise(rng));
  }
  std::map<std::uint32_t, Pose> left_truth;
  for (std::size_t i = 0; i < centres.size(); ++i) left_truth.emplace(static_cast<std::uint32_t>(i + 1), s.truth[i]);
  if (drift.rig) {
    s.model.cameras.emplace(2, camera);
    std::normal_distribution<double> scatter(0, drift.right_scatter_m > 0 ? drift.right_scatter_m : 1e-12);
    for (std::size_t i = 0; i < centres.size(); ++i) {
      const Eigen::Vector3d z = -up.cross(headings[i]), y = -up, x = y.cross(z);
      Eigen::Matrix3d r;
      r << x.transpose(), y.transpose(), z.transpose();
      const Eigen::Vector3d c = centres[i] + 0.5 * headings[i];
      ColmapImage im;
      im.id = static_cast<std::uint32_t>(1001 + i);
      im.camera_id = 2;
      char frame[24];
      std::snprintf(frame, sizeof(frame), "%05u", static_cast<unsigned>(i));
      im.name = std::string("img_") + frame + "_right.png";
      s.right_truth.emplace(im.id, Pose::FromCenter(Eigen::Quaterniond(r), c));
      const Eigen::Vector3d off(scatter(rng), scatter(rng), scatter(rng));
      im.pose = Pose::FromCenter(Eigen::Quaterniond(r * rm.transpose()), to_model(c + off));
      s.model.images.emplace(im.id, im);
      s.gps[im.name] = c + Eigen::Vector3d(gps_noise(rng), gps_noise(rng), gps_noise(rng));
      s.frames[im.name] = frame;
      s.frames[s.model.images.at(static_cast<std::uint32_t>(i + 1)).name] = frame;
    }
  }
  // Wall points along the street (left, and right with a rig), seen by every
  // camera of that side they project into.
  std::uniform_real_distribution<double> along(0, static_cast<double>(centres.size() - 1)), height(0, 5);
  std::uint64_t next = 1;
  const auto wall = [&](double side, const std::map<std::uint32_t, Pose>& cameras) {
    for (int k = 0; k < 3000; ++k) {
      const double u = along(rng);
      const std::size_t i0 = static_cast<std::size_t>(u);
      const std::size_t i1 = std::min(i0 + 1, centres.size() - 1);
      const double f = u - static_cast<double>(i0);
      const Eigen::Vector3d c = (1 - f) * centres[i0] + f * centres[i1];
      const Eigen::Vector3d h = ((1 - f) * headings[i0] + f * headings[i1]).normalized();
      const Eigen::Vector3d X = c + side * 8 * up.cross(h) + (height(rng) - 2) * up;
      ColmapPoint3D p;
      p.id = next;
      p.xyz = to_model(X);
      for (const auto& [id, pose] : cameras) {
        const Eigen::Vector3d xc = pose.Transform(X);
        if (xc.z() < 2 || xc.z() > 30) continue;
        const std::optional<Eigen::Vector2d> uv = camera.Project(xc);
        if (!uv || uv->x() < 0 || uv->y() < 0 || uv->x() > 512 || uv->y() > 384) continue;
        ColmapImage& im = s.model.images.at(id);
        p.track.push_back({im.id, static_cast<std::uint32_t>(im.points2d.size())});
        im.points2d.push_back(*uv + Eigen::Vector2d(px_noise(rng), px_noise(rng)));
        im.point3d_ids.push_back(p.id);
      }
      if (p.track.size() >= 2) s.model.points3d.emplace(next++, p);
    }
  };
  wall(1, left_truth);
  if (drift.rig) wall(-1, s.right_truth);
  return s;
}

class GpsAdjustmentTest : public ::testing::TestWithParam<Drift> {};

TEST_P(GpsAdjustmentTest, RecoversTheStreetFromAnUnalignedModelAndNoisyGps) {
  const Street s = MakeStreet(2.0, 11, GetParam());
  GpsAdjustmentReport rep;
  GpsAdjustmentOptions options;
  options.path_sigma_m = GetParam().path_sigma_m;
  const ColmapModel out = AdjustModelsToGps({s.model}, s.gps, options, &rep);
  ASSERT_EQ(out.images.size(), s.truth.size());
  std::vector<double> d_out, d_gps, rot_deg;
  for (const auto& [id, im] : out.images) {
    const Pose& t = s.truth[id - 1];
    d_out.push_back((im.pose.Center() - t.Center()).norm());
    d_gps.push_back((s.gps.at(im.name) - t.Center()).norm());
    rot_deg.push_back(im.pose.Quaternion().angularDistance(t.Quaternion()) * 180 / M_PI);
  }
  // The floor set by the GPS noise: the true shape moved by its best
  // similarity onto the GPS positions.
  Eigen::Matrix3Xd a(3, static_cast<Eigen::Index>(s.truth.size())), b(3, a.cols());
  Eigen::Index k = 0;
  for (const auto& [id, im] : out.images) {
    a.col(k) = s.truth[id - 1].Center();
    b.col(k++) = s.gps.at(im.name);
  }
  const Eigen::Matrix4d best = Eigen::umeyama(a, b, true);
  std::vector<double> d_best;
  for (Eigen::Index i = 0; i < k; ++i) {
    d_best.push_back((best.topLeftCorner<3, 3>() * a.col(i) + best.topRightCorner<3, 1>() - a.col(i)).norm());
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::cout << "centres to truth: median " << median(d_out) << " m (GPS " << median(d_gps)
            << " m, true shape best fitted to GPS " << median(d_best) << " m), rotation median " << median(rot_deg)
            << " deg, " << rep.points_after << " of " << rep.points_before << " points, " << rep.mean_error_px
            << " px, " << rep.mount_disagreeing << " started from the mount\n";
  // At least as good as the true shape moved onto the GPS positions (0.71 m
  // for this noise draw; the level-camera prior adds what GPS cannot say),
  // far better than the GPS positions themselves (2.9 m), with or without
  // the mapper's drift.
  EXPECT_LT(median(d_out), median(d_best) + 0.1);
  EXPECT_LT(median(d_out), median(d_gps) / 3);
  // The rotations are right up to the model's small overall turn.
  EXPECT_LT(*std::max_element(rot_deg.begin(), rot_deg.end()), 4.0);
  EXPECT_LT(*std::max_element(rot_deg.begin(), rot_deg.end()) - *std::min_element(rot_deg.begin(), rot_deg.end()),
            0.5);
  EXPECT_LT(rep.mean_error_px, 0.6);
  EXPECT_GT(rep.points_after, rep.points_before * 9 / 10);
  // The panned cameras start from the vehicle mount, not their rotation.
  if (GetParam().pan_deg > 0) {
    EXPECT_GE(rep.mount_disagreeing, 15);
  }
  // The output is a consistent model: every observation's point exists.
  for (const auto& [id, im] : out.images) {
    for (std::uint64_t p : im.point3d_ids) {
      if (p != kNoPoint3D) {
        EXPECT_TRUE(out.points3d.count(p));
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(MapperDrift, GpsAdjustmentTest,
                         ::testing::Values(Drift{1.0, 0.0}, Drift{0.02, 0.0}, Drift{0.02, 3.0},
                                           Drift{0.02, 3.0, 0.1}));

double MedianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The right camera's half of the model scattered by 4 m. Alone, the bundle
// adjustment pulls it back from its own images and GPS; tied to the left
// camera by the rig, both cameras' GPS readings count for one track.
TEST(GpsAdjustmentRigTest, ARigCarriesTheSoundCamerasTrackToTheBrokenOne) {
  Drift d;
  d.rig = true;
  d.right_scatter_m = 4.0;
  const Street s = MakeStreet(2.0, 13, d);
  const auto right_error = [&](const ColmapModel& out) {
    std::vector<double> e;
    for (const auto& [id, pose] : s.right_truth) e.push_back((out.images.at(id).pose.Center() - pose.Center()).norm());
    return MedianOf(e);
  };
  GpsAdjustmentOptions alone;
  GpsAdjustmentReport rep_alone, rep_rig;
  const double without = right_error(AdjustModelsToGps({s.model}, s.gps, alone, &rep_alone));
  GpsAdjustmentOptions tied = alone;
  tied.frame_of_image = s.frames;
  const double with = right_error(AdjustModelsToGps({s.model}, s.gps, tied, &rep_rig));
  std::cout << "right camera centres to truth: median " << without << " m alone, " << with << " m in the rig\n";
  EXPECT_EQ(rep_alone.rig_links, 0);
  EXPECT_EQ(rep_rig.rig_links, 93);
  // Measured 0.54 m alone and 0.45 m in the rig.
  EXPECT_LT(with, 0.5);
  EXPECT_LT(with, 0.9 * without);

  // The true rig, measured on the true poses and held fixed: the output's
  // frames keep it.
  std::vector<RigImage> truth;
  for (std::uint32_t id = 1; id <= s.truth.size(); ++id) {
    truth.push_back({s.frames.at(s.model.images.at(id).name), 1, s.truth[id - 1]});
  }
  for (const auto& [id, pose] : s.right_truth) truth.push_back({s.frames.at(s.model.images.at(id).name), 2, pose});
  GpsAdjustmentOptions calibrated = tied;
  calibrated.rig_calibration = MeasureRig(truth);
  ASSERT_EQ(calibrated.rig_calibration.size(), 1u);
  const ColmapModel out = AdjustModelsToGps({s.model}, s.gps, calibrated);
  EXPECT_LT(right_error(out), 0.5);
  std::vector<RigImage> adjusted;
  for (const auto& [id, im] : out.images) adjusted.push_back({s.frames.at(im.name), im.camera_id, im.pose});
  const Pose& want = calibrated.rig_calibration.at(2);
  const Pose got = MeasureRig(adjusted).at(2);
  EXPECT_LT(got.Quaternion().angularDistance(want.Quaternion()) * 180 / M_PI, 0.5);
  EXPECT_LT((got.Rotation().transpose() * got.Translation() - want.Rotation().transpose() * want.Translation()).norm(),
            0.1);
}

TEST(GpsAdjustmentRigTest, MeasureRigAveragesTheFramesRelativePoses) {
  // Camera 2 turned 30 degrees about y and 0.6 m to the side of camera 1;
  // camera 1 drives a curve. Frames jittered by 0.5 degrees and 2 cm, and one
  // frame grossly wrong (the median and the chordal mean ride over it).
  const Eigen::Matrix3d rel = Eigen::AngleAxisd(30 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d offset(0.6, 0.0, 0.1);  // camera 2's centre in camera 1's frame
  std::mt19937 rng(3);
  std::normal_distribution<double> jitter(0, 1);
  std::vector<RigImage> images;
  for (int i = 0; i < 40; ++i) {
    const Eigen::Matrix3d ra = Eigen::AngleAxisd(0.05 * i, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Vector3d ca(i, 0.2 * i, 1.0);
    const Eigen::Vector3d axis = Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng)).normalized();
    const double bad = i == 7 ? 20.0 : 1.0;
    const Eigen::Matrix3d rb = Eigen::AngleAxisd(bad * 0.5 * M_PI / 180, axis).toRotationMatrix() * rel * ra;
    const Eigen::Vector3d cb =
        ca + ra.transpose() * (offset + bad * 0.02 * Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng)));
    const std::string key = "f" + std::to_string(i);
    images.push_back({key, 1, Pose::FromCenter(Eigen::Quaterniond(ra), ca)});
    images.push_back({key, 2, Pose::FromCenter(Eigen::Quaterniond(rb), cb)});
  }
  images.push_back({"lonely", 3, Pose()});  // a camera never beside the reference: not in the rig
  const std::map<std::uint32_t, Pose> rig = MeasureRig(images);
  ASSERT_EQ(rig.size(), 1u);
  const Pose& p = rig.at(2);
  EXPECT_LT(p.Quaternion().angularDistance(Eigen::Quaterniond(rel)) * 180 / M_PI, 0.3);
  EXPECT_LT((-(p.Rotation().transpose() * p.Translation()) - offset).norm(), 0.02);
  EXPECT_TRUE(MeasureRig({images[0]}).empty());
}

// The street's verified pairs (images up to five frames apart) as the
// matchers would store them: E from the true relative pose, the matches
// those of the points both images see.
std::vector<TwoViewGeometry> StreetPairs(const Street& s) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, TwoViewGeometry> pairs;
  for (const auto& [pid, p] : s.model.points3d) {
    for (const ColmapTrackElement& a : p.track) {
      for (const ColmapTrackElement& b : p.track) {
        if (a.image_id >= b.image_id || b.image_id - a.image_id > 5) continue;
        TwoViewGeometry& g = pairs[{a.image_id, b.image_id}];
        g.image_id1 = a.image_id;
        g.image_id2 = b.image_id;
        g.matches.emplace_back(a.point2d_idx, b.point2d_idx);
      }
    }
  }
  std::vector<TwoViewGeometry> out;
  for (auto& [ids, g] : pairs) {
    const Pose &a = s.truth[ids.first - 1], &b = s.truth[ids.second - 1];
    const Eigen::Matrix3d r = b.Rotation() * a.Rotation().transpose();
    const Eigen::Vector3d t = b.Translation() - r * a.Translation();
    Eigen::Matrix3d tx;
    tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
    g.essential = tx * r;
    g.config = static_cast<int>(TwoViewConfig::kCalibrated);
    out.push_back(std::move(g));
  }
  return out;
}

// With the verified pairs, a second start is adjusted that ignores the
// mapper's rotations: here every one is 40 degrees off about its own random
// axis. Both starts are reported, the one ending nearer the GPS positions is
// kept, and from either the street comes out right. (The park slice where
// only the vehicle start recovers is measured in the README.)
TEST(GpsAdjustmentVehicleTest, BothStartsAreAdjustedAndTheNearerKept) {
  Street s = MakeStreet(2.0, 14);
  std::mt19937 rng(5);
  std::normal_distribution<double> axis(0, 1);
  for (auto& [id, im] : s.model.images) {
    const Eigen::Vector3d a = Eigen::Vector3d(axis(rng), axis(rng), axis(rng)).normalized();
    im.pose = Pose::FromCenter(Eigen::Quaterniond(Eigen::AngleAxisd(40 * M_PI / 180, a).toRotationMatrix() *
                                                  im.pose.Rotation()),
                               im.pose.Center());
  }
  GpsAdjustmentOptions options;
  options.two_view = StreetPairs(s);
  GpsAdjustmentReport rep;
  const ColmapModel out = AdjustModelsToGps({s.model}, s.gps, options, &rep);
  std::vector<double> e, rot_deg;
  for (const auto& [id, im] : out.images) {
    e.push_back((im.pose.Center() - s.truth[id - 1].Center()).norm());
    rot_deg.push_back(im.pose.Quaternion().angularDistance(s.truth[id - 1].Quaternion()) * 180 / M_PI);
  }
  std::cout << options.two_view.size() << " pairs; ends from GPS: as is " << rep.final_median_by_start_m["as is"]
            << " m, vehicle " << rep.final_median_by_start_m["vehicle"] << " m; kept " << rep.start
            << "; centres to truth: median " << MedianOf(e) << " m, rotations within "
            << *std::max_element(rot_deg.begin(), rot_deg.end()) << " deg\n";
  ASSERT_EQ(rep.final_median_by_start_m.size(), 2u);
  const bool vehicle = rep.final_median_by_start_m.at("vehicle") < rep.final_median_by_start_m.at("as is");
  EXPECT_EQ(rep.start, vehicle ? "vehicle" : "as is");
  EXPECT_EQ(rep.vehicle_started, vehicle ? 93 : 0);
  EXPECT_DOUBLE_EQ(rep.final_median_m, rep.final_median_by_start_m.at(rep.start));
  EXPECT_LT(MedianOf(e), 0.5);
  EXPECT_LT(*std::max_element(rot_deg.begin(), rot_deg.end()), 4.0);
  EXPECT_GT(rep.points_after, rep.points_before * 9 / 10);
}

TEST(GpsAdjustmentInputTest, RefusesImagesWithoutGpsAndInputsWithNothingToAdjust) {
  Street s = MakeStreet(2.0, 12);
  std::map<std::string, Eigen::Vector3d> gps = s.gps;
  gps.erase(s.model.images.begin()->second.name);
  EXPECT_THROW(AdjustModelsToGps({s.model}, gps, {}), InputError);
  EXPECT_THROW(AdjustModelsToGps({}, s.gps, {}), InputError);
  ColmapModel two;
  two.cameras = s.model.cameras;
  two.images.emplace(1, s.model.images.at(1));
  two.images.emplace(2, s.model.images.at(2));
  EXPECT_THROW(AdjustModelsToGps({two}, s.gps, {}), InputError);  // models under 3 images are left out
  // A three-image model 2 m long cannot be oriented by GPS: left out, the
  // other model still adjusted.
  ColmapModel shortm = two;
  shortm.images.clear();
  for (std::uint32_t id : {1u, 2u, 3u}) shortm.images.emplace(id, s.model.images.at(id));
  ColmapModel rest = s.model;
  for (std::uint32_t id : {1u, 2u, 3u}) rest.images.erase(id);
  for (auto& [pid, p] : rest.points3d) {
    p.track.erase(std::remove_if(p.track.begin(), p.track.end(), [](const ColmapTrackElement& e) { return e.image_id <= 3; }),
                  p.track.end());
  }
  GpsAdjustmentReport rep;
  const ColmapModel out = AdjustModelsToGps({shortm, rest}, s.gps, {}, &rep);
  EXPECT_EQ(rep.models, 1);
  EXPECT_EQ(rep.models_left_out, 1);
  EXPECT_EQ(out.images.size(), s.model.images.size() - 3);
  EXPECT_EQ(out.images.count(1), 0u);
}

}  // namespace
}  // namespace proca
