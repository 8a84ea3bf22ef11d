#include "dataset/synth/procedural_textures.h"

#include <algorithm>
#include <cmath>

#include "core/random.h"

namespace proca::synth {
namespace {

int Px(float metres, float density) { return std::max(1, static_cast<int>(std::lround(metres * density))); }

Rgb Jitter(Rng& rng, const Rgb& c, float amount) {
  const float s = 1 + static_cast<float>(rng.Uniform(-amount, amount));
  return {std::clamp(c.r * s * (1 + static_cast<float>(rng.Uniform(-amount, amount)) * 0.3f), 0.0f, 1.0f),
          std::clamp(c.g * s, 0.0f, 1.0f),
          std::clamp(c.b * s * (1 + static_cast<float>(rng.Uniform(-amount, amount)) * 0.3f), 0.0f, 1.0f)};
}

Rgb RandomColour(Rng& rng, float lo, float hi) {
  return {static_cast<float>(rng.Uniform(lo, hi)), static_cast<float>(rng.Uniform(lo, hi)),
          static_cast<float>(rng.Uniform(lo, hi))};
}

void FillEllipse(Canvas& c, float cx, float cy, float rx, float ry, Rgb colour, bool wrap) {
  const int x0 = static_cast<int>(std::floor(cx - rx)), x1 = static_cast<int>(std::ceil(cx + rx));
  const int y0 = static_cast<int>(std::floor(cy - ry)), y1 = static_cast<int>(std::ceil(cy + ry));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const float dx = (x + 0.5f - cx) / rx, dy = (y + 0.5f - cy) / ry;
      if (dx * dx + dy * dy > 1) continue;
      int xx = x, yy = y;
      if (wrap) {
        xx = ((x % c.width()) + c.width()) % c.width();
        yy = ((y % c.height()) + c.height()) % c.height();
      } else if (x < 0 || y < 0 || x >= c.width() || y >= c.height()) {
        continue;
      }
      c.At(xx, yy) = colour;
    }
  }
}

// A window: frame, glass with an interior (curtains, blinds or a lit room),
// mullions and a sill.
void PaintWindow(Canvas& c, int x0, int y0, int w, int h, float density, Rng& rng, Rgb frame) {
  const int f = std::max(1, Px(0.07f, density));
  c.FillRect(x0 - f, y0 - f, x0 + w + f, y0 + h + f, frame);
  const Rgb glass = Jitter(rng, {0.16f, 0.20f, 0.26f}, 0.3f);
  c.FillRect(x0, y0, x0 + w, y0 + h, glass);
  // Sky reflection: a brighter diagonal band.
  const float slope = static_cast<float>(rng.Uniform(0.3, 1.2));
  const float offset = static_cast<float>(rng.Uniform(0, w));
  for (int y = y0; y < y0 + h; ++y) {
    for (int x = x0; x < x0 + w; ++x) {
      const float d = (x - x0) - offset - slope * (y - y0) * 0.5f;
      if (d > 0 && d < w * 0.25f) c.At(x, y) = c.At(x, y) * 1.6f;
    }
  }
  switch (rng.Int(0, 3)) {
    case 0: {  // curtains on both sides
      const Rgb cur = RandomColour(rng, 0.3f, 0.9f);
      const int cw = static_cast<int>(w * rng.Uniform(0.15, 0.35));
      c.FillRect(x0, y0, x0 + cw, y0 + h, cur);
      c.FillRect(x0 + w - cw, y0, x0 + w, y0 + h, cur * 0.9f);
      break;
    }
    case 1: {  // blinds half down
      const int bh = static_cast<int>(h * rng.Uniform(0.2, 0.7));
      const Rgb blind = RandomColour(rng, 0.6f, 0.9f);
      for (int y = y0; y < y0 + bh; ++y) {
        const float stripe = ((y - y0) % std::max(2, Px(0.05f, density))) == 0 ? 0.7f : 1.0f;
        for (int x = x0; x < x0 + w; ++x) c.At(x, y) = blind * stripe;
      }
      break;
    }
    case 2: {  // a lit room with furniture blocks
      c.FillRect(x0, y0, x0 + w, y0 + h, Jitter(rng, {0.55f, 0.48f, 0.35f}, 0.3f));
      for (int k = 0; k < 3; ++k) {
        const int bw = rng.Int(2, std::max(3, w / 3)), bh = rng.Int(2, std::max(3, h / 2));
        const int bx = x0 + rng.Int(0, std::max(0, w - bw)), by = y0 + h - bh;
        c.FillRect(bx, by, bx + bw, by + bh, RandomColour(rng, 0.1f, 0.6f));
      }
      break;
    }
    default:
      break;  // plain dark glass
  }
  // Mullions: a cross or a single vertical bar.
  const int m = std::max(1, f / 2 + 1);
  c.FillRect(x0 + w / 2 - m / 2, y0, x0 + w / 2 - m / 2 + m, y0 + h, frame);
  if (rng.Chance(0.6)) c.FillRect(x0, y0 + h / 3, x0 + w, y0 + h / 3 + m, frame);
  // Sill.
  const int s = std::max(1, Px(0.08f, density));
  c.FillRect(x0 - 2 * f, y0 + h + f, x0 + w + 2 * f, y0 + h + f + s, frame * 0.85f);
}

void PaintBricks(Canvas& c, float density, Rgb base, Rng& rng) {
  const float bw = 0.25f * density, bh = 0.075f * density;
  const Rgb mortar = {0.72f, 0.70f, 0.66f};
  const int rows = static_cast<int>(std::ceil(c.height() / bh)) + 1;
  for (int r = 0; r < rows; ++r) {
    const float shift = (r % 2) * bw * 0.5f;
    const int cols = static_cast<int>(std::ceil(c.width() / bw)) + 2;
    for (int k = -1; k < cols; ++k) {
      const int x0 = static_cast<int>(k * bw + shift), x1 = static_cast<int>((k + 1) * bw + shift);
      const int y0 = static_cast<int>(r * bh), y1 = static_cast<int>((r + 1) * bh);
      c.FillRect(x0, y0, x1, y1, Jitter(rng, base, 0.18f));
      c.FillRect(x0, y1 - 1, x1, y1, mortar);
      c.FillRect(x1 - 1, y0, x1, y1, mortar);
    }
  }
}

// Curtain-wall panels with mullions, blinds and reflections.
void PaintGlassOffice(Canvas& c, const FacadeSpec& spec, float density, Rng& rng) {
  const int W = c.width(), H = c.height();
  const int pw = Px(static_cast<float>(rng.Uniform(1.2, 1.8)), density);
  const int ph = Px(spec.floor_height_m, density);
  const Rgb frame = Jitter(rng, {0.55f, 0.57f, 0.6f}, 0.2f);
  for (int py = 0; py < H; py += ph) {
    for (int px = 0; px < W; px += pw) {
      const Rgb glass = Jitter(rng, {0.22f, 0.30f, 0.38f}, 0.35f);
      c.FillRect(px, py, px + pw, py + ph, frame);
      const int f = std::max(1, Px(0.06f, density));
      c.FillRect(px + f, py + f, px + pw - f, py + ph - 3 * f, glass);
      if (rng.Chance(0.35)) {
        const int bh = static_cast<int>((ph - 4 * f) * rng.Uniform(0.2, 0.8));
        c.FillRect(px + f, py + f, px + pw - f, py + f + bh, RandomColour(rng, 0.5f, 0.85f));
      }
      // Reflections: blocks of other buildings and bright sky patches.
      for (int k = 0; k < rng.Int(2, 5); ++k) {
        const int rw = rng.Int(2, std::max(3, pw / 2)), rh = rng.Int(2, std::max(3, ph / 2));
        const int rx = px + f + rng.Int(0, std::max(0, pw - 2 * f - rw));
        const int ry = py + f + rng.Int(0, std::max(0, ph - 4 * f - rh));
        c.FillRect(rx, ry, rx + rw, ry + rh, glass * static_cast<float>(rng.Uniform(0.5, 1.9)));
      }
    }
  }
}

// Storeys of windows, and a door on the ground floor.
void PaintStoreys(Canvas& c, const FacadeSpec& spec, float density, Rng& rng, int floors, const Rgb& frame) {
  const int H = c.height();
  const float win_w = static_cast<float>(rng.Uniform(0.9, 1.6));
  const float win_h = static_cast<float>(rng.Uniform(1.2, 1.8));
  const float spacing = win_w + static_cast<float>(rng.Uniform(0.8, 2.2));
  const int n = std::max(1, static_cast<int>((spec.width_m - 0.6f) / spacing));
  const float margin = (spec.width_m - n * spacing) / 2 + (spacing - win_w) / 2;
  for (int fl = 0; fl < floors; ++fl) {
    const bool ground = fl == floors - 1;
    if (ground && spec.shopfront) continue;
    const float top = spec.height_m - (floors - fl) * spec.floor_height_m +
                      (spec.floor_height_m - win_h) * 0.45f;
    for (int k = 0; k < n; ++k) {
      if (ground && spec.door && k == n / 2) continue;  // the door goes here
      PaintWindow(c, Px(margin + k * spacing, density), Px(std::max(0.1f, top), density),
                  Px(win_w, density), Px(win_h, density), density, rng, frame);
    }
  }
  if (spec.door) {
    const float door_x = margin + (n / 2) * spacing + (win_w - 1.1f) / 2;
    const Rgb door = RandomColour(rng, 0.1f, 0.6f);
    const int x0 = Px(door_x, density), x1 = Px(door_x + 1.1f, density);
    const int y0 = Px(spec.height_m - 2.2f, density);
    c.FillRect(x0 - 2, y0 - 2, x1 + 2, H, frame);
    c.FillRect(x0, y0, x1, H, door);
    c.FillRect(x0 + (x1 - x0) / 5, y0 + (H - y0) / 6, x1 - (x1 - x0) / 5, y0 + (H - y0) / 2,
               door * 0.6f);
    FillEllipse(c, x1 - (x1 - x0) * 0.18f, y0 + (H - y0) * 0.55f, 2, 2, {0.8f, 0.7f, 0.3f}, false);
  }
}

// A shop's ground floor: a sign band with letter-like blocks, windows with
// displays.
void PaintShopfront(Canvas& c, const FacadeSpec& spec, float density, Rng& rng, const Rgb& frame) {
  const int W = c.width(), H = c.height();
  const float ground_h = std::min(spec.floor_height_m, spec.height_m);
  const int y_top = Px(spec.height_m - ground_h, density);
  // Sign band with letter-like blocks.
  const int band_h = Px(0.7f, density);
  const Rgb band = RandomColour(rng, 0.1f, 0.9f);
  c.FillRect(0, y_top, W, y_top + band_h, band);
  const Rgb ink = (band.r + band.g + band.b) > 1.5f ? Rgb{0.08f, 0.08f, 0.1f} : Rgb{0.95f, 0.95f, 0.9f};
  int x = Px(static_cast<float>(rng.Uniform(0.5, 2.0)), density);
  const int letters = rng.Int(5, 12);
  for (int k = 0; k < letters && x < W - 10; ++k) {
    const int lw = Px(static_cast<float>(rng.Uniform(0.2, 0.4)), density);
    const int lh = band_h * 3 / 5;
    const int ly = y_top + band_h / 5;
    c.FillRect(x, ly, x + lw, ly + lh, ink);
    // Counter holes make each glyph distinct.
    if (rng.Chance(0.6)) c.FillRect(x + lw / 3, ly + lh / 4, x + 2 * lw / 3, ly + lh / 2, band);
    if (rng.Chance(0.4)) c.FillRect(x + lw / 3, ly + lh * 3 / 5, x + lw, ly + lh * 4 / 5, band);
    x += lw + Px(static_cast<float>(rng.Uniform(0.06, 0.2)), density);
  }
  // Shop windows with displays, and a door.
  const int y0 = y_top + band_h + Px(0.15f, density);
  const int y1 = H - Px(0.5f, density);
  int sx = Px(0.3f, density);
  while (sx < W - Px(1.0f, density)) {
    const int sw = std::min(W - Px(0.3f, density) - sx, Px(static_cast<float>(rng.Uniform(1.5, 3.5)), density));
    PaintWindow(c, sx, y0, sw, y1 - y0, density, rng, frame);
    for (int k = 0; k < 5; ++k) {
      const int bw = std::max(2, sw / rng.Int(4, 8)), bh = std::max(2, (y1 - y0) / rng.Int(3, 6));
      const int bx = sx + rng.Int(0, std::max(0, sw - bw)), by = y1 - bh - rng.Int(0, (y1 - y0) / 3);
      c.FillRect(bx, by, bx + bw, by + bh, RandomColour(rng, 0.1f, 0.95f));
    }
    sx += sw + Px(static_cast<float>(rng.Uniform(0.3, 1.2)), density);
  }
}

// A square of one colour broken up by grain of `feature_m` metres.
Canvas GrainedSquare(float size_m, float density, Rgb colour, float feature_m, float amount, std::uint32_t seed,
                     int octaves) {
  const int N = Px(size_m, density);
  Canvas c(N, N, colour);
  c.AddGrain(feature_m * density, amount, seed, octaves);
  return c;
}

}  // namespace

Canvas PaintFacade(const FacadeSpec& spec, float density) {
  Rng rng(spec.seed, 1);
  const int W = Px(spec.width_m, density), H = Px(spec.height_m, density);
  Canvas c(W, H, spec.base);
  switch (spec.style) {
    case FacadeStyle::kBrick:
      PaintBricks(c, density, spec.base, rng);
      break;
    case FacadeStyle::kPlaster:
      c.AddGrain(0.6f * density, 0.25f, spec.seed + 7, 3);
      break;
    case FacadeStyle::kSiding: {
      const int plank = std::max(2, Px(0.18f, density));
      for (int y = 0; y < H; ++y) {
        const float shade = (y % plank == 0) ? 0.65f : (y % plank == 1 ? 0.85f : 1.0f);
        for (int x = 0; x < W; ++x) c.At(x, y) = spec.base * shade;
      }
      break;
    }
    case FacadeStyle::kGlassOffice:
      PaintGlassOffice(c, spec, density, rng);
      break;
  }
  // Storeys of windows (the office style already is all windows).
  const int floors = std::max(1, static_cast<int>(spec.height_m / spec.floor_height_m));
  const Rgb frame = rng.Chance(0.5) ? Rgb{0.9f, 0.9f, 0.88f} : Jitter(rng, {0.25f, 0.22f, 0.2f}, 0.3f);
  if (spec.style != FacadeStyle::kGlassOffice) PaintStoreys(c, spec, density, rng, floors, frame);
  if (spec.shopfront) PaintShopfront(c, spec, density, rng, frame);
  // A few posters, plaques, vents and stains.
  for (int k = 0; k < rng.Int(1, 4); ++k) {
    const int pw = Px(static_cast<float>(rng.Uniform(0.3, 1.0)), density);
    const int ph = Px(static_cast<float>(rng.Uniform(0.3, 1.2)), density);
    const int px = rng.Int(0, std::max(0, W - pw));
    const int py = std::max(0, H - Px(static_cast<float>(rng.Uniform(1.0, 2.5)), density) - ph);
    c.FillRect(px, py, px + pw, py + ph, RandomColour(rng, 0.2f, 0.95f));
    c.FillRect(px + pw / 4, py + ph / 4, px + pw * 3 / 4, py + ph / 2, RandomColour(rng, 0.05f, 0.9f));
  }
  // A cornice line under the roof and a plinth.
  c.FillRect(0, 0, W, Px(0.25f, density), spec.base * 0.7f);
  c.FillRect(0, H - Px(0.35f, density), W, H, spec.base * 0.6f);
  c.AddGrain(0.15f * density, 0.12f, spec.seed + 3, 3);
  c.AddGrain(2.5f * density, 0.18f, spec.seed + 5, 2);  // weathering
  return c;
}

Canvas PaintRoad(float length_m, float width_m, float parking_m, float density, std::uint32_t seed) {
  Rng rng(seed, 2);
  const int W = Px(length_m, density), H = Px(width_m, density);
  Canvas c(W, H, {0.33f, 0.33f, 0.34f});
  c.AddGrain(0.08f * density, 0.35f, seed + 1, 3);
  c.AddGrain(1.5f * density, 0.25f, seed + 2, 3);
  // Patches and manholes.
  for (int k = 0; k < static_cast<int>(length_m / 6); ++k) {
    const int pw = Px(static_cast<float>(rng.Uniform(0.5, 2.5)), density);
    const int ph = Px(static_cast<float>(rng.Uniform(0.4, 1.5)), density);
    const int px = rng.Int(0, W - 1), py = rng.Int(0, std::max(0, H - ph));
    const float shade = static_cast<float>(rng.Uniform(0.7, 1.25));
    for (int y = py; y < std::min(H, py + ph); ++y) {
      for (int x = px; x < px + pw; ++x) c.At(x % W, y) = c.At(x % W, y) * shade;
    }
  }
  for (int k = 0; k < static_cast<int>(length_m / 15); ++k) {
    FillEllipse(c, static_cast<float>(rng.Uniform(0, W)), static_cast<float>(rng.Uniform(H * 0.3, H * 0.7)),
                0.35f * density, 0.35f * density, {0.2f, 0.2f, 0.21f}, true);
  }
  const Rgb white{0.92f, 0.92f, 0.9f}, yellow{0.9f, 0.75f, 0.2f};
  const int line = std::max(1, Px(0.12f, density));
  // Centre line: double yellow.
  c.FillRect(0, H / 2 - line * 2, W, H / 2 - line, yellow);
  c.FillRect(0, H / 2 + line, W, H / 2 + line * 2, yellow);
  // Lane / parking boundaries: dashed white.
  for (float u = 0; u < length_m; u += 9.0f) {
    const int x0 = Px(u, density), x1 = Px(u + 3.0f, density);
    for (float v : {parking_m, width_m - parking_m}) {
      const int y = Px(v, density);
      c.FillRect(x0, y - line / 2, x1, y - line / 2 + line, white);
    }
  }
  // Parking stall ticks.
  for (float u = 0; u < length_m; u += 6.0f) {
    const int x = Px(u, density);
    c.FillRect(x, 0, x + line, Px(parking_m * 0.4f, density), white);
    c.FillRect(x, H - Px(parking_m * 0.4f, density), x + line, H, white);
  }
  // Occasional arrows and text-like markings in the lanes.
  for (float u = 10; u < length_m - 5; u += static_cast<float>(rng.Uniform(14, 30))) {
    const int x = Px(u, density);
    const int y = Px(rng.Chance(0.5) ? width_m * 0.35f : width_m * 0.65f, density);
    c.FillRect(x, y - line, x + Px(2.0f, density), y + line, white);
    for (int k = 0; k < Px(0.6f, density); ++k) {
      c.FillRect(x + Px(2.0f, density) + k, y - Px(0.5f, density) + k, x + Px(2.0f, density) + k + 1,
                 y + Px(0.5f, density) - k, white);
    }
  }
  return c;
}

Canvas PaintPavers(float length_m, float width_m, float density, std::uint32_t seed) {
  Rng rng(seed, 3);
  const int W = Px(length_m, density), H = Px(width_m, density);
  Canvas c(W, H, {0.6f, 0.6f, 0.58f});
  const float slab_u = 0.6f * density, slab_v = 0.6f * density;
  for (int r = 0; r * slab_v < H; ++r) {
    const float shift = (r % 2) * slab_u * 0.5f;
    for (int k = -1; k * slab_u < W + slab_u; ++k) {
      const int x0 = static_cast<int>(k * slab_u + shift), x1 = static_cast<int>((k + 1) * slab_u + shift);
      const int y0 = static_cast<int>(r * slab_v), y1 = static_cast<int>((r + 1) * slab_v);
      c.FillRect(x0, y0, x1, y1, Jitter(rng, {0.62f, 0.61f, 0.58f}, 0.15f));
      c.FillRect(x0, y1 - 1, x1, y1, {0.35f, 0.34f, 0.33f});
      c.FillRect(x1 - 1, y0, x1, y1, {0.35f, 0.34f, 0.33f});
    }
  }
  for (int k = 0; k < static_cast<int>(length_m * width_m / 4); ++k) {  // stains, gum
    FillEllipse(c, static_cast<float>(rng.Uniform(0, W)), static_cast<float>(rng.Uniform(0, H)),
                static_cast<float>(rng.Uniform(0.02, 0.12)) * density,
                static_cast<float>(rng.Uniform(0.02, 0.12)) * density,
                Jitter(rng, {0.4f, 0.4f, 0.38f}, 0.3f), true);
  }
  c.AddGrain(0.05f * density, 0.2f, seed + 1, 2);
  return c;
}

Canvas PaintGrass(float size_m, float density, Rgb colour, std::uint32_t seed) {
  Rng rng(seed, 4);
  const int N = Px(size_m, density);
  Canvas c(N, N, colour);
  c.AddGrain(0.04f * density, 0.4f, seed + 1, 2);
  c.AddGrain(1.2f * density, 0.35f, seed + 2, 3);
  // Clover, dandelions, bare soil, leaves.
  for (int k = 0; k < static_cast<int>(size_m * size_m * 1.5f); ++k) {
    const float r = static_cast<float>(rng.Uniform(0.02, 0.09)) * density;
    Rgb spot = rng.Chance(0.5) ? Rgb{0.42f, 0.33f, 0.2f} : (rng.Chance(0.5) ? Rgb{0.85f, 0.8f, 0.3f}
                                                                            : colour * 0.55f);
    FillEllipse(c, static_cast<float>(rng.Uniform(0, N)), static_cast<float>(rng.Uniform(0, N)), r,
                r * static_cast<float>(rng.Uniform(0.6, 1.4)), spot, true);
  }
  return c;
}

Canvas PaintGravel(float size_m, float density, std::uint32_t seed) {
  Rng rng(seed, 5);
  const int N = Px(size_m, density);
  Canvas c(N, N, {0.62f, 0.57f, 0.5f});
  for (int k = 0; k < static_cast<int>(size_m * size_m * 60); ++k) {
    const float r = static_cast<float>(rng.Uniform(0.01, 0.035)) * density;
    FillEllipse(c, static_cast<float>(rng.Uniform(0, N)), static_cast<float>(rng.Uniform(0, N)), r, r,
                Jitter(rng, {0.6f, 0.56f, 0.5f}, 0.35f), true);
  }
  c.AddGrain(1.0f * density, 0.2f, seed + 1, 3);
  return c;
}

Canvas PaintBark(float size_m, float density, std::uint32_t seed) {
  const int N = Px(size_m, density);
  Canvas c(N, N, {0.36f, 0.28f, 0.2f});
  for (int y = 0; y < N; ++y) {
    for (int x = 0; x < N; ++x) {
      const float n = Fbm(x * 6.0f / N, y * 0.8f / N * 6, 3, seed);
      c.At(x, y) = c.At(x, y) * (0.55f + 0.9f * n);
    }
  }
  c.AddGrain(0.05f * density, 0.3f, seed + 1, 2);
  return c;
}

Canvas PaintLeaves(float size_m, float density, std::uint32_t seed) {
  Rng rng(seed, 6);
  const int N = Px(size_m, density);
  Canvas c(N, N, {0.35f, 0.35f, 0.35f});
  for (int k = 0; k < static_cast<int>(size_m * size_m * 45); ++k) {
    const float r = static_cast<float>(rng.Uniform(0.04, 0.16)) * density;
    const float l = static_cast<float>(rng.Uniform(0.3, 1.0));
    FillEllipse(c, static_cast<float>(rng.Uniform(0, N)), static_cast<float>(rng.Uniform(0, N)), r,
                r * static_cast<float>(rng.Uniform(0.4, 0.9)), {l, l * 0.97f, l * 0.9f}, true);
  }
  c.AddGrain(0.8f * density, 0.4f, seed + 2, 3);  // clumps in light and shade
  return c;
}

Canvas PaintRoofTiles(float size_m, float density, Rgb colour, std::uint32_t seed) {
  Rng rng(seed, 7);
  const int N = Px(size_m, density);
  Canvas c(N, N, colour);
  const float tw = 0.3f * density, th = 0.2f * density;
  for (int r = 0; r * th < N; ++r) {
    for (int k = 0; k * tw < N + tw; ++k) {
      const int x0 = static_cast<int>(k * tw + (r % 2) * tw / 2), x1 = static_cast<int>(x0 + tw);
      const int y0 = static_cast<int>(r * th), y1 = static_cast<int>((r + 1) * th);
      c.FillRect(x0, y0, x1, y1, Jitter(rng, colour, 0.15f));
      c.FillRect(x0, y1 - 2, x1, y1, colour * 0.55f);
      c.FillRect(x1 - 1, y0, x1, y1, colour * 0.7f);
    }
  }
  c.AddGrain(1.5f * density, 0.2f, seed + 1, 2);
  return c;
}

Canvas PaintPlainWall(float size_m, float density, Rgb colour, std::uint32_t seed) {
  return GrainedSquare(size_m, density, colour, 0.3f, 0.25f, seed, 3);
}

Canvas PaintFence(float size_m, float density, std::uint32_t seed) {
  Rng rng(seed, 8);
  const int N = Px(size_m, density);
  Canvas c(N, N, {0.2f, 0.25f, 0.15f});  // the hedge behind the gaps
  c.AddGrain(0.1f * density, 0.5f, seed + 1, 2);
  const float pitch = 0.14f * density;
  for (int k = 0; k * pitch < N; ++k) {
    const Rgb wood = Jitter(rng, {0.85f, 0.83f, 0.78f}, 0.08f);
    c.FillRect(static_cast<int>(k * pitch), 0, static_cast<int>(k * pitch + pitch * 0.7f), N, wood);
  }
  c.FillRect(0, N / 5, N, N / 5 + Px(0.08f, density), {0.75f, 0.72f, 0.68f});
  c.FillRect(0, N * 3 / 4, N, N * 3 / 4 + Px(0.08f, density), {0.75f, 0.72f, 0.68f});
  c.AddGrain(0.4f * density, 0.15f, seed + 2, 2);
  return c;
}

Canvas PaintSign(float width_m, float height_m, float density, std::uint32_t seed) {
  Rng rng(seed, 9);
  const int W = Px(width_m, density), H = Px(height_m, density);
  const Rgb bg = RandomColour(rng, 0.05f, 0.95f);
  Canvas c(W, H, bg);
  const int b = std::max(1, Px(0.04f, density));
  c.FillRect(0, 0, W, b, {0.95f, 0.95f, 0.95f});
  c.FillRect(0, H - b, W, H, {0.95f, 0.95f, 0.95f});
  c.FillRect(0, 0, b, H, {0.95f, 0.95f, 0.95f});
  c.FillRect(W - b, 0, W, H, {0.95f, 0.95f, 0.95f});
  const Rgb ink = (bg.r + bg.g + bg.b) > 1.5f ? Rgb{0.05f, 0.05f, 0.08f} : Rgb{0.97f, 0.97f, 0.95f};
  for (int row = 0; row < 3; ++row) {
    int x = 3 * b;
    const int y = 3 * b + row * (H - 6 * b) / 3;
    const int lh = (H - 6 * b) / 4;
    while (x < W - 4 * b) {
      const int lw = std::max(1, Px(static_cast<float>(rng.Uniform(0.03, 0.1)), density));
      if (rng.Chance(0.8)) c.FillRect(x, y, x + lw, y + lh, ink);
      x += lw + std::max(1, Px(0.03f, density));
    }
  }
  return c;
}

Canvas PaintMetal(float size_m, float density, std::uint32_t seed) {
  return GrainedSquare(size_m, density, {0.45f, 0.47f, 0.5f}, 0.2f, 0.3f, seed, 3);
}

Canvas PaintVehicleBody(float size_m, float density, std::uint32_t seed) {
  Rng rng(seed, 10);
  const int N = Px(size_m, density);
  Canvas c(N, N, {0.85f, 0.85f, 0.85f});
  // Panel seams, handles, a stripe.
  for (int k = 0; k < 4; ++k) {
    const int x = rng.Int(0, N - 1);
    c.FillRect(x, 0, x + 1, N, {0.35f, 0.35f, 0.35f});
  }
  const int y = rng.Int(N / 4, N / 2);
  c.FillRect(0, y, N, y + std::max(1, Px(0.05f, density)), {0.5f, 0.5f, 0.5f});
  for (int k = 0; k < 3; ++k) {
    c.FillRect(rng.Int(0, N - 8), y + 3, rng.Int(0, N - 8) + Px(0.15f, density), y + 3 + Px(0.04f, density),
               {0.2f, 0.2f, 0.2f});
  }
  c.AddGrain(1.0f * density, 0.08f, seed + 1, 2);
  return c;
}

Canvas PaintVehicleGlass(float size_m, float density, std::uint32_t seed) {
  return GrainedSquare(size_m, density, {0.12f, 0.14f, 0.17f}, 0.8f, 0.5f, seed, 2);
}

Canvas PaintClothes(float size_m, float density, std::uint32_t seed) {
  Rng rng(seed, 11);
  const int N = Px(size_m, density);
  Canvas c(N, N, RandomColour(rng, 0.1f, 0.8f));
  const int split = N / 2;
  c.FillRect(0, split, N, N, RandomColour(rng, 0.05f, 0.5f));  // trousers
  c.FillRect(0, 0, N, N / 8, {0.8f, 0.65f, 0.55f});             // face and hands
  c.AddGrain(0.1f * density, 0.2f, seed + 1, 2);
  return c;
}

Canvas PaintDetail(int size_px, std::uint32_t seed) {
  Rng rng(seed, 12);
  Canvas c(size_px, size_px, {0.5f, 0.5f, 0.5f});
  c.AddGrain(6.0f, 0.5f, seed + 1, 3);
  for (int k = 0; k < size_px * size_px / 40; ++k) {
    const float r = static_cast<float>(rng.Uniform(1.0, 5.0));
    const float l = static_cast<float>(rng.Uniform(0.1, 0.9));
    FillEllipse(c, static_cast<float>(rng.Uniform(0, size_px)), static_cast<float>(rng.Uniform(0, size_px)), r,
                r * static_cast<float>(rng.Uniform(0.5, 1.0)), {l, l, l}, true);
  }
  return c;
}

}  // namespace proca::synth
