// Mip-mapped 8-bit RGB textures with trilinear, wrapping lookups: the
// synthetic world's surfaces. Mip-mapping keeps distant texture from
// aliasing, so features stay stable from frame to frame.
#pragma once

#include <cstdint>
#include <vector>

namespace proca::synth {

struct Rgb {
  float r = 0, g = 0, b = 0;
};
inline Rgb operator*(const Rgb& a, const Rgb& b) { return {a.r * b.r, a.g * b.g, a.b * b.b}; }
inline Rgb operator*(const Rgb& a, float s) { return {a.r * s, a.g * s, a.b * s}; }
inline Rgb operator+(const Rgb& a, const Rgb& b) { return {a.r + b.r, a.g + b.g, a.b + b.b}; }
inline Rgb Mix(const Rgb& a, const Rgb& b, float t) { return a * (1 - t) + b * t; }

// An image being painted: float RGB in [0, 1], converted to a Texture once.
class Canvas {
 public:
  Canvas(int width, int height, Rgb fill = {});
  int width() const { return width_; }
  int height() const { return height_; }
  Rgb& At(int x, int y) { return pixels_[static_cast<std::size_t>(y) * width_ + x]; }
  const Rgb& At(int x, int y) const { return pixels_[static_cast<std::size_t>(y) * width_ + x]; }
  // Axis-aligned rectangle [x0, x1) x [y0, y1), clipped.
  void FillRect(int x0, int y0, int x1, int y1, Rgb colour);
  // Multiplies every pixel by (1 - amount + amount * noise) with fBm noise of
  // the given feature size in pixels: breaks up flat areas so SIFT finds
  // structure everywhere.
  void AddGrain(float feature_px, float amount, std::uint32_t seed, int octaves = 4);

 private:
  int width_, height_;
  std::vector<Rgb> pixels_;
};

class Texture {
 public:
  Texture() = default;
  // Power-of-two sizes are not required; mip levels halve until 1 pixel.
  explicit Texture(const Canvas& canvas);

  int width() const { return levels_.empty() ? 0 : levels_[0].width; }
  int height() const { return levels_.empty() ? 0 : levels_[0].height; }
  // (u, v) in level-0 texels, wrapping; lod = log2(texels per pixel).
  Rgb Sample(float u, float v, float lod) const;
  std::size_t Bytes() const;

 private:
  struct Level {
    int width, height;
    std::vector<std::uint8_t> rgb;
  };
  Rgb Bilinear(const Level& level, float u, float v) const;
  std::vector<Level> levels_;
};

}  // namespace proca::synth
