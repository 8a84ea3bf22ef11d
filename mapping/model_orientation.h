// Bringing one COLMAP model into the ENU frame of its GPS positions, the
// first steps of the GPS adjustment (gps_adjustment.h): the rotation from
// GPS directions and a level horizon, centres from a local scale fit, and
// the vehicle frame and camera mount that expose wrong mapper rotations.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mapping/colmap_model.h"
#include "mapping/gps_adjustment.h"

namespace proca {

// One image of one model, in sequence order.
struct TrackImage {
  const ColmapImage* image;
  Eigen::Vector3d centre;  // in the model's frame
  Eigen::Vector3d gps;
};

// The rotation closest to m in the Frobenius norm (U diag(1, 1, ±1) V^T):
// serves Kabsch alignment and the chordal mean of rotations alike.
Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& m);

// The rotation taking the model's frame into ENU (the header's step 1).
// Throws InputError when the GPS track has too few baselines to orient it.
Eigen::Quaterniond OrientModel(const std::vector<TrackImage>& items, const GpsAdjustmentOptions& options);

// Centres from a scale and offset fitted to the GPS positions of the
// sequence neighbours (step 2), after rotating by `r`; an image that is not
// `usable` gets the smoothed GPS track.
std::vector<Eigen::Vector3d> LocalCentres(const std::vector<TrackImage>& items, const Eigen::Matrix3d& r,
                                          const std::vector<char>& usable, const GpsAdjustmentOptions& options);

// Vehicle frame per image from the GPS track (x along the heading, z up;
// columns: vehicle-to-ENU), the heading fitted over `span_m` of track.
std::vector<Eigen::Matrix3d> VehicleFrames(const std::vector<TrackImage>& items, double span_m);

// The cameras' mount on the vehicle (vehicle-to-camera) most of `mounts`
// agree on; `agrees[i]` says whether mounts[i] is within 10 degrees of it.
Eigen::Matrix3d VehicleMount(const std::vector<Eigen::Matrix3d>& mounts, std::vector<char>* agrees);

}  // namespace proca
