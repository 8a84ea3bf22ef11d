#include "dataset/synth/conditions.h"

#include <cmath>
#include <ctime>
#include <iterator>
#include <stdexcept>
#include <string>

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

// How a weather looks. The sun's azimuth is drawn around 160° and, where
// `azimuth_spread` > 0, again around `azimuth`; its elevation is drawn
// around `elevation` where `elevation_spread` > 0 (the draws in that order,
// so a seed gives the same look it always has).
struct WeatherLook {
  const char* weather;
  float elevation, elevation_spread;
  float azimuth, azimuth_spread;
  int hour;  // UTC; 16 is 11:00 in Pittsburgh (UTC-5), roughly
  WeatherLight light;
};

constexpr Rgb kWhiteCloud{0.92f, 0.93f, 0.95f};
constexpr Rgb kNeutral{1, 1, 1};

// The last row is the fallback: Overcast. Cloudy keeps faint shadows: the
// sun is behind broken cloud.
const WeatherLook kWeatherLooks[] = {
    {"Sunny", 48, 6, 0, 0, 16, {{1.05f, 0.98f, 0.88f}, {0.30f, 0.34f, 0.42f}, true, {0.25f, 0.45f, 0.85f},
     {0.70f, 0.80f, 0.95f}, 0.15f, kWhiteCloud, {0.75f, 0.82f, 0.92f}, 0.002f, kNeutral, false, 1.0f}},
    {"Low Sun", 14, 4, 215, 15, 20, {{1.10f, 0.78f, 0.50f}, {0.26f, 0.27f, 0.36f}, true, {0.30f, 0.42f, 0.75f},
     {0.95f, 0.78f, 0.60f}, 0.25f, kWhiteCloud, {0.90f, 0.78f, 0.65f}, 0.004f, {1.06f, 0.98f, 0.88f}, false, 1.0f}},
    {"Cloudy", 40, 0, 0, 0, 16, {{0.32f, 0.32f, 0.32f}, {0.52f, 0.54f, 0.58f}, true, {0.55f, 0.60f, 0.70f},
     {0.80f, 0.82f, 0.85f}, 0.7f, kWhiteCloud, {0.78f, 0.80f, 0.83f}, 0.006f, {0.97f, 1.0f, 1.04f}, false, 1.0f}},
    {"Overcast", 40, 0, 0, 0, 16, {{0, 0, 0}, {0.70f, 0.72f, 0.76f}, false, {0.70f, 0.71f, 0.73f},
     {0.82f, 0.82f, 0.83f}, 1.0f, {0.62f, 0.63f, 0.66f}, {0.75f, 0.76f, 0.78f}, 0.012f, {0.94f, 0.99f, 1.06f}, true,
     0.95f}},
};

const WeatherLook& WeatherLookOf(const std::string& weather) {
  for (const WeatherLook& w : kWeatherLooks) {
    if (weather == w.weather) return w;
  }
  return kWeatherLooks[std::size(kWeatherLooks) - 1];
}

}  // namespace

Look LookOf(const Condition& c, unsigned seed) {
  Rng rng(seed, static_cast<std::uint64_t>(c.domain));
  const WeatherLook& w = WeatherLookOf(c.weather);
  float azimuth = 160 + static_cast<float>(rng.Uniform(-25, 25));
  float elevation = w.elevation;
  if (w.elevation_spread > 0) elevation += static_cast<float>(rng.Uniform(-w.elevation_spread, w.elevation_spread));
  if (w.azimuth_spread > 0) azimuth = w.azimuth + static_cast<float>(rng.Uniform(-w.azimuth_spread, w.azimuth_spread));
  Look look;
  static_cast<WeatherLight&>(look) = w.light;
  look.foliage = c.foliage;
  look.snow = c.snow ? 0.85f : 0.0f;
  if (c.snow) {
    look.ambient = look.ambient * 1.15f;  // light bounced off the snow
    look.white_balance = {0.95f, 0.99f, 1.08f};
    look.haze_per_metre *= 1.5f;
    look.exposure *= 1.3f;  // the camera's auto-exposure under a bright snow cover
  }
  look.exposure *= static_cast<float>(rng.Uniform(0.94, 1.06));
  look.towards_sun = SunVector(azimuth, elevation);
  look.start_time_s = UnixTimeUtc(c.date, w.hour, rng.Int(0, 50));
  return look;
}

}  // namespace proca::synth
