// Deterministic randomness for the synthetic world: the same seed gives the
// same world, byte for byte, whatever the standard library or thread count.
// (std:: distributions are implementation-defined, so they are not used.)
#pragma once

#include <cmath>
#include <cstdint>

namespace proca {

inline std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

inline std::uint32_t Hash32(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

inline std::uint32_t Hash32(std::uint32_t a, std::uint32_t b) { return Hash32(a ^ Hash32(b + 0x9e3779b9u)); }
inline std::uint32_t Hash32(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  return Hash32(Hash32(a, b), c);
}
// Uniform in [0, 1).
inline float HashUnit(std::uint32_t h) { return static_cast<float>(h >> 8) * (1.0f / 16777216.0f); }

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(SplitMix64(seed)) {}
  Rng(std::uint64_t seed, std::uint64_t stream) : state_(SplitMix64(SplitMix64(seed) ^ stream)) {}

  std::uint64_t Next() {
    state_ += 0x9e3779b97f4a7c15ull;
    return SplitMix64(state_);
  }
  // Uniform in [0, 1).
  double Unit() { return static_cast<double>(Next() >> 11) * (1.0 / 9007199254740992.0); }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Unit(); }
  int Int(int lo, int hi_inclusive) {
    return lo + static_cast<int>(Next() % static_cast<std::uint64_t>(hi_inclusive - lo + 1));
  }
  bool Chance(double p) { return Unit() < p; }
  // Standard normal by Box-Muller (one value per call; deterministic).
  double Normal() {
    const double u1 = 1.0 - Unit(), u2 = Unit();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::uint64_t state_;
};

// Smooth value noise on an integer lattice, in [0, 1].
inline float ValueNoise(float x, float y, std::uint32_t seed) {
  const float fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int32_t>(fx), iy = static_cast<std::int32_t>(fy);
  const float tx = x - fx, ty = y - fy;
  const float sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  const auto h = [seed](std::int32_t a, std::int32_t b) {
    return HashUnit(Hash32(static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b), seed));
  };
  const float a = h(ix, iy), b = h(ix + 1, iy), c = h(ix, iy + 1), d = h(ix + 1, iy + 1);
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}

// Fractal sum of value noise, in [0, 1].
inline float Fbm(float x, float y, int octaves, std::uint32_t seed) {
  float sum = 0, amplitude = 0.5f, norm = 0;
  for (int i = 0; i < octaves; ++i) {
    sum += amplitude * ValueNoise(x, y, seed + 101u * static_cast<std::uint32_t>(i));
    norm += amplitude;
    x *= 2.03f;
    y *= 2.03f;
    amplitude *= 0.5f;
  }
  return sum / norm;
}

}  // namespace proca
