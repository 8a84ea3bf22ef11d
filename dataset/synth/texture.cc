#include "dataset/synth/texture.h"

#include <algorithm>
#include <cmath>

#include "core/random.h"

namespace proca::synth {

Canvas::Canvas(int width, int height, Rgb fill)
    : width_(width), height_(height), pixels_(static_cast<std::size_t>(width) * height, fill) {}

void Canvas::FillRect(int x0, int y0, int x1, int y1, Rgb colour) {
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, width_);
  y1 = std::min(y1, height_);
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) At(x, y) = colour;
  }
}

void Canvas::AddGrain(float feature_px, float amount, std::uint32_t seed, int octaves) {
  const float inv = 1.0f / feature_px;
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const float n = Fbm(x * inv, y * inv, octaves, seed);
      At(x, y) = At(x, y) * (1 - amount + amount * 2 * n);
    }
  }
}

namespace {
std::uint8_t ToByte(float v) {
  return static_cast<std::uint8_t>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f);
}
}  // namespace

Texture::Texture(const Canvas& canvas) {
  Level base{canvas.width(), canvas.height(), {}};
  base.rgb.resize(static_cast<std::size_t>(base.width) * base.height * 3);
  for (int y = 0; y < base.height; ++y) {
    for (int x = 0; x < base.width; ++x) {
      const Rgb& c = canvas.At(x, y);
      std::uint8_t* p = &base.rgb[(static_cast<std::size_t>(y) * base.width + x) * 3];
      p[0] = ToByte(c.r);
      p[1] = ToByte(c.g);
      p[2] = ToByte(c.b);
    }
  }
  levels_.push_back(std::move(base));
  while (levels_.back().width > 1 || levels_.back().height > 1) {
    const Level& prev = levels_.back();
    Level next{std::max(1, prev.width / 2), std::max(1, prev.height / 2), {}};
    next.rgb.resize(static_cast<std::size_t>(next.width) * next.height * 3);
    for (int y = 0; y < next.height; ++y) {
      for (int x = 0; x < next.width; ++x) {
        for (int c = 0; c < 3; ++c) {
          int sum = 0;
          for (int dy = 0; dy < 2; ++dy) {
            for (int dx = 0; dx < 2; ++dx) {
              const int sx = std::min(2 * x + dx, prev.width - 1);
              const int sy = std::min(2 * y + dy, prev.height - 1);
              sum += prev.rgb[(static_cast<std::size_t>(sy) * prev.width + sx) * 3 + c];
            }
          }
          next.rgb[(static_cast<std::size_t>(y) * next.width + x) * 3 + c] =
              static_cast<std::uint8_t>((sum + 2) / 4);
        }
      }
    }
    levels_.push_back(std::move(next));
  }
}

Rgb Texture::Bilinear(const Level& level, float u, float v) const {
  // Texel centres at integer + 0.5.
  u -= 0.5f;
  v -= 0.5f;
  const float fu = std::floor(u), fv = std::floor(v);
  const float tu = u - fu, tv = v - fv;
  const auto wrap = [](int i, int n) {
    i %= n;
    return i < 0 ? i + n : i;
  };
  const int x0 = wrap(static_cast<int>(fu), level.width), x1 = wrap(x0 + 1, level.width);
  const int y0 = wrap(static_cast<int>(fv), level.height), y1 = wrap(y0 + 1, level.height);
  const std::uint8_t* a = &level.rgb[(static_cast<std::size_t>(y0) * level.width + x0) * 3];
  const std::uint8_t* b = &level.rgb[(static_cast<std::size_t>(y0) * level.width + x1) * 3];
  const std::uint8_t* c = &level.rgb[(static_cast<std::size_t>(y1) * level.width + x0) * 3];
  const std::uint8_t* d = &level.rgb[(static_cast<std::size_t>(y1) * level.width + x1) * 3];
  const float wa = (1 - tu) * (1 - tv), wb = tu * (1 - tv), wc = (1 - tu) * tv, wd = tu * tv;
  constexpr float k = 1.0f / 255.0f;
  return {(a[0] * wa + b[0] * wb + c[0] * wc + d[0] * wd) * k,
          (a[1] * wa + b[1] * wb + c[1] * wc + d[1] * wd) * k,
          (a[2] * wa + b[2] * wb + c[2] * wc + d[2] * wd) * k};
}

Rgb Texture::Sample(float u, float v, float lod) const {
  if (levels_.empty()) return {1, 0, 1};
  const float max_level = static_cast<float>(levels_.size() - 1);
  lod = std::clamp(lod, 0.0f, max_level);
  const int l0 = static_cast<int>(lod);
  const int l1 = std::min(l0 + 1, static_cast<int>(max_level));
  const float t = lod - static_cast<float>(l0);
  // Level-0 texel coordinates scaled to each level's own size.
  const auto at_level = [&](int l) {
    const Level& level = levels_[l];
    return Bilinear(level, u * level.width / width(), v * level.height / height());
  };
  const Rgb c0 = at_level(l0);
  if (t < 1e-3f || l1 == l0) return c0;
  return Mix(c0, at_level(l1), t);
}

std::size_t Texture::Bytes() const {
  std::size_t n = 0;
  for (const Level& l : levels_) n += l.rgb.size();
  return n;
}

}  // namespace proca::synth
