// The drivable route: a smooth curve in the local ENU plane, sampled every
// metre and addressed by arc length s.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace proca::synth {

class Route {
 public:
  // Gentle curves and straights, curvature at most about 1/70 m.
  static Route Generate(double length_m, std::uint64_t seed);

  double length() const { return static_cast<double>(points_.size() - 1); }
  Eigen::Vector2d Position(double s) const;
  double Heading(double s) const;  // radians, counter-clockwise from east
  Eigen::Vector2d Forward(double s) const;
  Eigen::Vector2d Left(double s) const;
  // A point `lateral` metres to the left of the centre line at s.
  Eigen::Vector2d Offset(double s, double lateral) const { return Position(s) + Left(s) * lateral; }

 private:
  std::vector<Eigen::Vector2d> points_;
  std::vector<double> headings_;
};

}  // namespace proca::synth
