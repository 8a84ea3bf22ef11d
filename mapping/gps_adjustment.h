// GPS-only maps: the incremental mapper's models moved into the local ENU
// frame of the GPS positions and bundle-adjusted together with the GPS
// positions as priors on the camera centres.
//
// Why not model_aligner's similarity alone: on a street the mapper's scale
// drifts, and where cameras travel sideways along a facade it can mistake
// the travel for a pan (steps shrinking 50x while the model turns by more
// than 100 degrees); one similarity per model cannot follow that, and
// centres nearly on a line leave the roll about the road free. So the start
// is built from what the mapper gets right and the rest from the vehicle:
//  1. per model, the rotation into ENU from long-baseline directions
//     between camera centres (RANSAC, then refined), with the cameras level
//     (x axis horizontal) and upright fixing the roll a straight road
//     leaves free;
//  2. the camera's mount on the vehicle (vehicle frame: the GPS heading and
//     up), as most images agree on it; images whose rotation disagrees by
//     more than 10 degrees start from that mount and the smoothed GPS
//     track, the others from their own rotation and a scale and offset
//     fitted to the GPS positions of their sequence neighbours;
//  3. the tracks re-triangulated from those poses, then four rounds of a
//     robust Ceres bundle adjustment of every pose and point, intrinsics
//     fixed, each centre pulled to its GPS position by 1/sigma and each
//     camera's x axis to level (2 degrees); each round picks its
//     observations afresh from every track, and those still off by more
//     than `max_error_px` at the end are dropped;
//  4. with a rig (frame_of_image), each frame's images are tied to the rig's
//     relative poses (estimated with the rest, or given and fixed); two
//     starts are adjusted — the images as they are, and every non-reference
//     image restarted from its frame's reference image and the rig;
//  5. with the database's two-view geometries, a start that ignores the
//     mapper's poses: rotations from the pairs and the vehicle
//     (vehicle_rotations.h), centres from the smoothed GPS track.
// Of all the starts adjusted, the one ending nearest the GPS positions is
// kept.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geometry/pose.h"
#include "mapping/colmap_model.h"
#include "mapping/two_view_geometry.h"

namespace proca {

struct GpsAdjustmentOptions {
  double gps_sigma_m = 2.0;         // GPS noise per axis
  double horizon_weight = 1.0;      // 0: no level-horizon prior
  int neighbours = 15;              // images on each side for the local scale fit
  double min_baseline_m = 15.0;     // shortest GPS baseline used for directions
  double max_error_px = 4.0;        // observations above this are dropped at the end
  int max_iterations = 100;         // per bundle-adjustment round
  // Start images whose mapper rotation is off from the camera's mount on a
  // vehicle following the GPS track (rigid mount, level road).
  bool vehicle_mount = true;
  // Second differences of consecutive centres of one camera (m): the path
  // of a vehicle is smooth and its frames evenly spaced. 0: no path prior.
  double path_sigma_m = 0;
  // A rigid camera rig: images with the same frame key (image name -> key)
  // were taken at one instant by cameras fixed to each other. Each camera's
  // pose relative to the rig's reference camera (the lowest camera id) is
  // estimated once, every frame pulled to it with these sigmas, and its
  // images start from the reference image's pose. An empty map: no rig.
  // Why: the mapper can scatter one camera's part of a model while the
  // other's is sound, and each camera's GPS readings carry their own noise.
  std::map<std::string, std::string> frame_of_image;
  double rig_offset_sigma_m = 0.05;
  double rig_rotation_sigma_deg = 0.2;
  // A known rig (camera id -> that camera's pose in the reference camera's
  // frame, x_b = R x_a + t), e.g. measured on a map where both cameras came
  // out sound; held fixed. Cameras not listed are estimated.
  std::map<std::uint32_t, Pose> rig_calibration;
  // The matchers' verified pairs (the map's database): with any, another
  // start is adjusted, every rotation from the pairs' relative rotations and
  // the GPS heading (vehicle_rotations.h) and every centre from the smoothed
  // GPS track. Why: in open, low-texture scenes the mapper's models come out
  // spun by tens of degrees, and no start built on them recovers.
  std::vector<TwoViewGeometry> two_view;
  int threads = 2;
};

struct GpsAdjustmentReport {
  int models = 0;
  int models_left_out = 0;  // under three images, or too short to orient
  int images = 0;
  int points_before = 0, points_after = 0;
  int observations_after = 0;
  int mount_disagreeing = 0;  // images started from the vehicle mount
  int rig_links = 0;          // images tied to their frame's reference camera
  int vehicle_started = 0;    // images the kept start took from the two-view geometries and the heading
  // Every start adjusted ("as is", "rig restart", "vehicle") and where it
  // ended (final_median_m); `start` names the one kept.
  std::string start = "as is";
  std::map<std::string, double> final_median_by_start_m;
  double start_median_m = 0;  // centres to GPS before the bundle adjustment
  double final_median_m = 0;  // and after
  double mean_error_px = 0;
};

// One posed image of a rig: its frame key and camera.
struct RigImage {
  std::string frame;
  std::uint32_t camera = 0;
  Pose pose;  // world to camera
};
// The rig the images show: per camera other than the reference (the lowest
// camera id among frames holding two cameras), its pose in the reference
// camera's frame (x_b = R x_a + t) — the chordal mean of the frames'
// relative rotations and the per-axis median of their offsets.
std::map<std::uint32_t, Pose> MeasureRig(const std::vector<RigImage>& images);

// Every image of `models` must have a GPS position in `gps_enu` (by name);
// image ids must be unique across the models (one database). Returns one
// model in the ENU frame holding the images of every model that could be
// oriented (three images or more, GPS baselines of min_baseline_m); throws
// InputError when none could.
ColmapModel AdjustModelsToGps(const std::vector<ColmapModel>& models,
                              const std::map<std::string, Eigen::Vector3d>& gps_enu,
                              const GpsAdjustmentOptions& options, GpsAdjustmentReport* report = nullptr);

}  // namespace proca
