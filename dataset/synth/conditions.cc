#include "dataset/synth/conditions.h"

#include <cmath>
#include <ctime>
#include <stdexcept>

#include "core/random.h"

namespace proca::synth {

namespace {

long long UnixTimeUtc(const std::string& date, int hour, int minute) {
  std::tm tm{};
  tm.tm_year = std::stoi(date.substr(0, 4)) - 1900;
  tm.tm_mon = std::stoi(date.substr(5, 2)) - 1;
  tm.tm_mday = std::stoi(date.substr(8, 2));
  tm.tm_hour = hour;
  tm.tm_min = minute;
  return static_cast<long long>(timegm(&tm));
}

Eigen::Vector3f SunVector(float azimuth_deg, float elevation_deg) {
  // Azimuth clockwise from north, ENU world.
  const float az = azimuth_deg * static_cast<float>(M_PI) / 180.0f;
  const float el = elevation_deg * static_cast<float>(M_PI) / 180.0f;
  return Eigen::Vector3f(std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el));
}

}  // namespace

Look LookOf(const Condition& c, unsigned seed) {
  Rng rng(seed, static_cast<std::uint64_t>(c.domain));
  Look look;
  look.foliage = c.foliage;
  look.snow = c.snow ? 0.85f : 0.0f;
  look.wet_road = false;
  look.cloud_colour = {0.92f, 0.93f, 0.95f};
  look.white_balance = {1, 1, 1};
  look.exposure = 1.0f;
  float azimuth = 160 + static_cast<float>(rng.Uniform(-25, 25));
  float elevation = 45;
  int hour = 16;  // 11:00 in Pittsburgh (UTC-5), roughly
  if (c.weather == "Sunny") {
    elevation = 48 + static_cast<float>(rng.Uniform(-6, 6));
    look.sun = {1.05f, 0.98f, 0.88f};
    look.ambient = {0.30f, 0.34f, 0.42f};
    look.shadows = true;
    look.sky_zenith = {0.25f, 0.45f, 0.85f};
    look.sky_horizon = {0.70f, 0.80f, 0.95f};
    look.cloud_cover = 0.15f;
    look.haze = {0.75f, 0.82f, 0.92f};
    look.haze_per_metre = 0.002f;
  } else if (c.weather == "Low Sun") {
    elevation = 14 + static_cast<float>(rng.Uniform(-4, 4));
    azimuth = 215 + static_cast<float>(rng.Uniform(-15, 15));
    hour = 20;
    look.sun = {1.10f, 0.78f, 0.50f};
    look.ambient = {0.26f, 0.27f, 0.36f};
    look.shadows = true;
    look.sky_zenith = {0.30f, 0.42f, 0.75f};
    look.sky_horizon = {0.95f, 0.78f, 0.60f};
    look.cloud_cover = 0.25f;
    look.haze = {0.90f, 0.78f, 0.65f};
    look.haze_per_metre = 0.004f;
    look.white_balance = {1.06f, 0.98f, 0.88f};
  } else if (c.weather == "Cloudy") {
    elevation = 40;
    look.sun = {0.32f, 0.32f, 0.32f};
    look.ambient = {0.52f, 0.54f, 0.58f};
    look.shadows = true;  // soft and faint: the sun is behind broken cloud
    look.sky_zenith = {0.55f, 0.60f, 0.70f};
    look.sky_horizon = {0.80f, 0.82f, 0.85f};
    look.cloud_cover = 0.7f;
    look.haze = {0.78f, 0.80f, 0.83f};
    look.haze_per_metre = 0.006f;
    look.white_balance = {0.97f, 1.0f, 1.04f};
  } else {  // Overcast
    elevation = 40;
    look.sun = {0, 0, 0};
    look.ambient = {0.70f, 0.72f, 0.76f};
    look.shadows = false;
    look.sky_zenith = {0.70f, 0.71f, 0.73f};
    look.sky_horizon = {0.82f, 0.82f, 0.83f};
    look.cloud_cover = 1.0f;
    look.cloud_colour = {0.62f, 0.63f, 0.66f};
    look.haze = {0.75f, 0.76f, 0.78f};
    look.haze_per_metre = 0.012f;
    look.white_balance = {0.94f, 0.99f, 1.06f};
    look.wet_road = true;
    look.exposure = 0.95f;
  }
  if (c.snow) {
    look.ambient = look.ambient * 1.15f;  // light bounced off the snow
    look.white_balance = {0.95f, 0.99f, 1.08f};
    look.haze_per_metre *= 1.5f;
    look.exposure *= 1.3f;  // the camera's auto-exposure under a bright snow cover
  }
  look.exposure *= static_cast<float>(rng.Uniform(0.94, 1.06));
  look.towards_sun = SunVector(azimuth, elevation);
  look.start_time_s = UnixTimeUtc(c.date, hour, rng.Int(0, 50));
  return look;
}

}  // namespace proca::synth
