// The twelve CMU-Seasons conditions (docs/cmu-seasons.md) and the render
// parameters each one maps to.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "dataset/cmu_conditions.h"
#include "dataset/synth/texture.h"

namespace proca::synth {

// The conditions themselves are CMU-Seasons facts (dataset/cmu_conditions.h).
using proca::AllConditions;
using proca::Condition;
using proca::ConditionByDate;
using proca::Foliage;
using proca::FoliageName;

// What the weather decides of a look: the light, the sky and the air.
struct WeatherLight {
  Rgb sun;                      // direct light colour x intensity
  Rgb ambient;                  // sky light colour x intensity
  bool shadows;
  Rgb sky_zenith, sky_horizon;
  float cloud_cover;            // 0..1
  Rgb cloud_colour;
  Rgb haze;
  float haze_per_metre;
  Rgb white_balance;            // colour temperature
  bool wet_road;
  float exposure;
};

// Everything the renderer needs to know about a condition's look.
struct Look : WeatherLight {
  Eigen::Vector3f towards_sun;  // unit vector, world ENU
  Foliage foliage;
  float snow;                   // 0..1 coverage of upward-facing ground and roofs
  // Unix time (UTC) of the traversal's first frame.
  long long start_time_s;
};

// `seed` adds small per-traversal variation (sun azimuth, exposure) so two
// traversals of one condition do not look identical.
Look LookOf(const Condition& condition, unsigned seed);

}  // namespace proca::synth
