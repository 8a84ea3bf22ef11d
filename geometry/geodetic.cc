#include "geometry/geodetic.h"

#include <algorithm>
#include <cmath>

#include <GeographicLib/LocalCartesian.hpp>

#include "core/input_error.h"
#include "core/text_io.h"

namespace proca {

struct LocalEnuFrame::Impl {
  GeographicLib::LocalCartesian frame;
};

LocalEnuFrame::LocalEnuFrame(const GeodeticPoint& origin) : origin_(origin) {
  if (!(std::abs(origin.latitude_deg) <= 90) || !(std::abs(origin.longitude_deg) <= 180) ||
      !(std::abs(origin.altitude_m) <= kMaxMetres)) {
    throw InputError("ENU origin must be a valid latitude, longitude and altitude (within 1e7 m)");
  }
  impl_ = std::make_unique<Impl>(
      Impl{GeographicLib::LocalCartesian(origin.latitude_deg, origin.longitude_deg, origin.altitude_m)});
}

LocalEnuFrame::~LocalEnuFrame() = default;
LocalEnuFrame::LocalEnuFrame(const LocalEnuFrame& other)
    : origin_(other.origin_), impl_(std::make_unique<Impl>(*other.impl_)) {}
LocalEnuFrame& LocalEnuFrame::operator=(const LocalEnuFrame& other) {
  origin_ = other.origin_;
  impl_ = std::make_unique<Impl>(*other.impl_);
  return *this;
}

Eigen::Vector3d LocalEnuFrame::ToEnu(const GeodeticPoint& p) const {
  Eigen::Vector3d e;
  impl_->frame.Forward(p.latitude_deg, p.longitude_deg, p.altitude_m, e.x(), e.y(), e.z());
  return e;
}

GeodeticPoint LocalEnuFrame::ToGeodetic(const Eigen::Vector3d& enu) const {
  GeodeticPoint p;
  impl_->frame.Reverse(enu.x(), enu.y(), enu.z(), p.latitude_deg, p.longitude_deg, p.altitude_m);
  return p;
}

GeodeticPose GeodeticPoseOf(const LocalEnuFrame& frame, const Pose& world_to_camera) {
  // The rows of the world-to-camera rotation are the camera's axes in the world.
  const Eigen::Matrix3d r = world_to_camera.Rotation();
  const Eigen::Vector3d right = r.row(0), down = r.row(1), forward = r.row(2);
  constexpr double kDeg = 180.0 / M_PI;
  GeodeticPose g;
  g.position = frame.ToGeodetic(world_to_camera.Center());
  g.heading_deg = std::atan2(forward.x(), forward.y()) * kDeg;
  if (g.heading_deg < 0) g.heading_deg += 360;
  g.pitch_deg = std::asin(std::clamp(forward.z(), -1.0, 1.0)) * kDeg;
  g.roll_deg = std::atan2(-right.z(), -down.z()) * kDeg;
  return g;
}

}  // namespace proca
