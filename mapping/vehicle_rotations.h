// Camera rotations of a vehicle's image sequences in the ENU frame, from the
// relative rotations of verified image pairs and the GPS track alone — for
// when the incremental mapper's rotations cannot be trusted: in open,
// low-texture scenes (a park: grass, sky, trees far off) it mistakes
// sideways travel for turns and its models end up spun by tens of degrees,
// while each pair's own essential matrix still gives its relative rotation
// to a fraction of a degree.
//  1. Each camera's mount on the vehicle (vehicle-to-camera): its direction
//     of travel in the camera frame — the robust mean over pairs of that
//     camera's images at most `max_gap` apart in the sequence, from the
//     earlier to the later — with the camera's x axis level.
//  2. Every image starts at its mount and its vehicle frame (GPS heading,
//     up).
//  3. One robust least-squares problem over all rotations: each pair's
//     relative rotation (pair_sigma_deg, Cauchy) and each image's mount on
//     its vehicle frame (vehicle_sigma_deg: what the GPS heading is worth).
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include <Eigen/Core>

#include "mapping/two_view_geometry.h"

namespace proca {

struct SequenceImage {
  std::uint32_t id = 0, camera = 0;
  int index = 0;  // position in its camera's sequence (time order)
  // Vehicle-to-ENU: columns heading, left, up (the GPS track's direction at
  // the image, levelled).
  Eigen::Matrix3d vehicle = Eigen::Matrix3d::Identity();
};

struct PairRotation {
  std::uint32_t a = 0, b = 0;
  RelativePose pose;  // x_b = R x_a + t
};

struct VehicleRotationOptions {
  double pair_sigma_deg = 0.5;
  double vehicle_sigma_deg = 5.0;
  // Pairs whose relative rotation is further than this from the start's are
  // left out: wrong matches between cameras looking apart, far pairs of the
  // spatial matcher whose essential matrix fits the wrong points.
  double max_pair_deviation_deg = 20.0;
  int max_gap = 5;        // sequence steps between the images of a travel pair
  int min_travel_pairs = 3;  // a camera with fewer has no mount: its images are left out
  int threads = 2;
};

struct VehicleRotationReport {
  int pairs = 0;                                   // relative rotations used
  int pairs_left_out = 0;                          // off by max_pair_deviation_deg from the start
  std::map<std::uint32_t, int> travel_pairs;        // per camera
  std::map<std::uint32_t, Eigen::Matrix3d> mounts;  // per camera, vehicle-to-camera
};

// World-to-camera rotations (ENU) by image id, for the images of cameras
// with a mount.
std::map<std::uint32_t, Eigen::Matrix3d> VehicleRotations(const std::vector<SequenceImage>& images,
                                                          const std::vector<PairRotation>& pairs,
                                                          const VehicleRotationOptions& options,
                                                          VehicleRotationReport* report = nullptr);

}  // namespace proca
