// Geodetic coordinates <-> a local East-North-Up frame (WGS84), through
// GeographicLib's LocalCartesian. proca's world frame for geo-tagged maps is
// this ENU frame: x east, y north, z up, metres.
#pragma once

#include <memory>

#include <Eigen/Core>

#include "geometry/pose.h"

namespace proca {

struct GeodeticPoint {
  double latitude_deg = 0, longitude_deg = 0, altitude_m = 0;
};

class LocalEnuFrame {
 public:
  explicit LocalEnuFrame(const GeodeticPoint& origin);
  ~LocalEnuFrame();
  LocalEnuFrame(const LocalEnuFrame& other);
  LocalEnuFrame& operator=(const LocalEnuFrame& other);

  const GeodeticPoint& origin() const { return origin_; }
  Eigen::Vector3d ToEnu(const GeodeticPoint& point) const;
  GeodeticPoint ToGeodetic(const Eigen::Vector3d& enu) const;

 private:
  struct Impl;
  GeodeticPoint origin_;
  std::unique_ptr<Impl> impl_;
};

// A camera on the globe: its centre in WGS84 (height above the ellipsoid)
// and its attitude in the ENU frame of the map's origin, degrees: heading of
// the viewing direction clockwise from north (0 to 360), pitch of it above
// the horizon, roll about it (the image's right side down is positive).
struct GeodeticPose {
  GeodeticPoint position;
  double heading_deg = 0, pitch_deg = 0, roll_deg = 0;
};

// `world_to_camera` in a world frame that is `frame`'s ENU (camera axes x
// right, y down, z forward, as COLMAP's).
GeodeticPose GeodeticPoseOf(const LocalEnuFrame& frame, const Pose& world_to_camera);

}  // namespace proca
