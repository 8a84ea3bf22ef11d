#include "geometry/geodetic.h"

#include <cmath>

#include <GeographicLib/LocalCartesian.hpp>

#include "core/input_error.h"

namespace proca {

struct LocalEnuFrame::Impl {
  GeographicLib::LocalCartesian frame;
};

LocalEnuFrame::LocalEnuFrame(const GeodeticPoint& origin) : origin_(origin) {
  if (!(std::abs(origin.latitude_deg) <= 90) || !(std::abs(origin.longitude_deg) <= 180) ||
      !std::isfinite(origin.altitude_m)) {
    throw InputError("ENU origin must be a valid latitude, longitude and altitude");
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

}  // namespace proca
