// Geodetic coordinates <-> a local East-North-Up frame (WGS84), through
// GeographicLib's LocalCartesian. proca's world frame for geo-tagged maps is
// this ENU frame: x east, y north, z up, metres.
#pragma once

#include <memory>

#include <Eigen/Core>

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

}  // namespace proca
