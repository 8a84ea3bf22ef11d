#include "dataset/synth/route.h"

#include <algorithm>
#include <cmath>

#include "core/random.h"

namespace proca::synth {

Route Route::Generate(double length_m, std::uint64_t seed) {
  Rng rng(seed, 20);
  Route r;
  const int n = static_cast<int>(std::ceil(length_m)) + 1;
  // Curvature as a sum of slow sinusoids, clipped to straights near zero.
  double wavelengths[3], phases[3], amps[3];
  for (int k = 0; k < 3; ++k) {
    wavelengths[k] = rng.Uniform(120, 420);
    phases[k] = rng.Uniform(0, 2 * M_PI);
    amps[k] = rng.Uniform(0.004, 0.008);
  }
  double heading = rng.Uniform(0, 2 * M_PI);
  Eigen::Vector2d p(0, 0);
  for (int i = 0; i < n; ++i) {
    r.points_.push_back(p);
    r.headings_.push_back(heading);
    double k = 0;
    for (int j = 0; j < 3; ++j) k += amps[j] * std::sin(2 * M_PI * i / wavelengths[j] + phases[j]);
    k = std::abs(k) < 0.004 ? 0.0 : k - std::copysign(0.004, k);
    k = std::clamp(k, -1.0 / 70, 1.0 / 70);
    const double mid = heading + 0.5 * k;
    p += Eigen::Vector2d(std::cos(mid), std::sin(mid));
    heading += k;
  }
  return r;
}

Eigen::Vector2d Route::Position(double s) const {
  s = std::clamp(s, 0.0, length());
  const auto i = std::min(static_cast<std::size_t>(s), points_.size() - 2);
  const double t = s - static_cast<double>(i);
  return points_[i] * (1 - t) + points_[i + 1] * t;
}

double Route::Heading(double s) const {
  s = std::clamp(s, 0.0, length());
  const auto i = std::min(static_cast<std::size_t>(s), points_.size() - 2);
  const double t = s - static_cast<double>(i);
  return headings_[i] * (1 - t) + headings_[i + 1] * t;
}

Eigen::Vector2d Route::Forward(double s) const {
  const double h = Heading(s);
  return {std::cos(h), std::sin(h)};
}

Eigen::Vector2d Route::Left(double s) const {
  const double h = Heading(s);
  return {-std::sin(h), std::cos(h)};
}

}  // namespace proca::synth
