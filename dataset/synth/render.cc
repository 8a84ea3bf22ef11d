#include "dataset/synth/render.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/random.h"

namespace proca::synth {
namespace {

float Smoothstep(float a, float b, float x) {
  const float t = std::clamp((x - a) / (b - a), 0.0f, 1.0f);
  return t * t * (3 - 2 * t);
}

float Luminance(const Rgb& c) { return 0.3f * c.r + 0.59f * c.g + 0.11f * c.b; }

// Camera response: a soft shoulder instead of hard clipping, as a real
// sensor and its tone curve would.
struct ToneCurve {
  std::array<std::uint8_t, 2048> lut;
  ToneCurve() {
    const float norm = 1.0f - std::exp(-1.6f * 1.25f);
    for (std::size_t i = 0; i < lut.size(); ++i) {
      const float x = 2.0f * static_cast<float>(i) / (lut.size() - 1);
      const float y = (1.0f - std::exp(-1.6f * x)) / norm;
      lut[i] = static_cast<std::uint8_t>(std::clamp(y, 0.0f, 1.0f) * 255.0f + 0.5f);
    }
  }
  std::uint8_t operator()(float x) const {
    const int i = static_cast<int>(std::clamp(x, 0.0f, 2.0f) * 0.5f * (lut.size() - 1) + 0.5f);
    return lut[static_cast<std::size_t>(i)];
  }
};

Rgb FoliageColour(Foliage foliage, float variant) {
  const Rgb summer = Mix(Rgb{0.20f, 0.34f, 0.10f}, Rgb{0.34f, 0.46f, 0.16f}, variant);
  if (foliage == Foliage::kFoliage) return summer;
  // Autumn: from late green through yellow and orange to red.
  const float t = (variant - 0.3f) / 0.7f;
  if (t < 0.33f) return Mix(Rgb{0.38f, 0.42f, 0.12f}, Rgb{0.72f, 0.58f, 0.12f}, t * 3);
  if (t < 0.66f) return Mix(Rgb{0.72f, 0.58f, 0.12f}, Rgb{0.78f, 0.36f, 0.08f}, (t - 0.33f) * 3);
  return Mix(Rgb{0.78f, 0.36f, 0.08f}, Rgb{0.55f, 0.14f, 0.06f}, (t - 0.66f) * 3);
}

Rgb Sky(const Look& look, const Eigen::Vector3f& dir, std::uint32_t seed) {
  const float elev = std::max(dir.z(), 0.0f);
  Rgb c = Mix(look.sky_horizon, look.sky_zenith, std::sqrt(elev));
  if (dir.z() > 0.01f && look.cloud_cover > 0) {
    const float x = dir.x() / dir.z() * 0.6f, y = dir.y() / dir.z() * 0.6f;
    const float n = Fbm(x, y, 4, seed);
    const float cover = Smoothstep(1.05f - look.cloud_cover, 1.25f - look.cloud_cover * 0.6f, n);
    c = Mix(c, look.cloud_colour * (0.85f + 0.3f * n), cover * 0.9f);
  }
  const float sun_dot = std::max(0.0f, dir.dot(look.towards_sun));
  c = c + look.sun * (0.35f * std::pow(sun_dot, 48.0f));
  return c;
}

}  // namespace

bool CrownInLeaf(Foliage foliage, float variant) {
  switch (foliage) {
    case Foliage::kFoliage:
      return true;
    case Foliage::kMixed:
      return variant >= 0.3f;
    case Foliage::kNone:
      return false;
  }
  return true;
}

void RenderImage(const Scene& scene, const Look& look, const ShadowMap& shadows,
                 const std::vector<const SceneObject*>& objects, const RenderCamera& cam,
                 std::uint32_t sky_seed, VisibilityBuffer* vis, RenderedImage* out) {
  static const ToneCurve tone;
  RasterizeVisibility(cam, objects, vis);
  const int W = cam.width, H = cam.height;
  out->width = W;
  out->height = H;
  out->rgb.assign(static_cast<std::size_t>(W) * H * 3, 0);
  out->mask.assign(static_cast<std::size_t>(W) * H, 0);
  const Eigen::Vector3f centre = cam.Center();
  const float focal = 0.5f * (cam.fx + cam.fy);
  const Rgb snow_white{0.9f, 0.92f, 0.96f};
  std::size_t masked = 0;
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      const std::size_t idx = static_cast<std::size_t>(y) * W + x;
      const Eigen::Vector3f ray = cam.RayDirection(x, y);
      const Eigen::Vector3f dir = ray.normalized();
      Rgb colour;
      const std::uint32_t oi = vis->object[idx];
      if (oi == kNoObject) {
        colour = dir.z() >= 0 ? Sky(look, dir, sky_seed) : look.haze;
      } else {
        const SceneObject& obj = *objects[oi];
        const Triangle& tri = obj.mesh.triangles[vis->triangle[idx]];
        const Eigen::Vector3f& p0 = obj.mesh.positions[tri.v[0]];
        const Eigen::Vector3f e1 = obj.mesh.positions[tri.v[1]] - p0;
        const Eigen::Vector3f e2 = obj.mesh.positions[tri.v[2]] - p0;
        // Exact ray-triangle intersection (Moller-Trumbore) for the
        // perspective-correct barycentrics; clamped for edge pixels.
        const Eigen::Vector3f pv = dir.cross(e2);
        const float det = e1.dot(pv);
        float b1 = 0, b2 = 0, dist = vis->depth[idx] * ray.norm();
        if (std::abs(det) > 1e-12f) {
          const Eigen::Vector3f tv = centre - p0;
          b1 = tv.dot(pv) / det;
          const Eigen::Vector3f qv = tv.cross(e1);
          b2 = dir.dot(qv) / det;
          b1 = std::clamp(b1, 0.0f, 1.0f);
          b2 = std::clamp(b2, 0.0f, 1.0f - b1);
          const float t = e2.dot(qv) / det;
          if (t > 0) dist = t;
        }
        const Eigen::Vector3f point = centre + dir * dist;
        Eigen::Vector3f normal = e1.cross(e2).normalized();
        if (normal.dot(dir) > 0) normal = -normal;
        const Eigen::Vector2f uv = obj.mesh.uvs[tri.v[0]] * (1 - b1 - b2) +
                                   obj.mesh.uvs[tri.v[1]] * b1 + obj.mesh.uvs[tri.v[2]] * b2;
        const Material& mat = scene.materials[tri.material];
        const float cos_view = std::max(std::abs(normal.dot(dir)), 0.03f);
        const float footprint = dist / (focal * std::sqrt(cos_view));
        const float lod = std::log2(std::max(footprint * mat.texels_per_metre, 1e-6f));
        Rgb albedo = scene.textures[mat.texture].Sample(uv.x() * mat.texels_per_metre,
                                                        uv.y() * mat.texels_per_metre, lod);
        if (scene.detail_texture >= 0 && mat.detail > 0 && lod < 3.0f) {
          const float k = 4 * mat.texels_per_metre;
          const float d = scene.textures[scene.detail_texture].Sample(uv.x() * k, uv.y() * k, lod + 2).r;
          albedo = albedo * (1.0f + mat.detail * 2.0f * (d - 0.5f));
        }
        albedo = albedo * (mat.surface == Surface::kFoliage ? FoliageColour(look.foliage, obj.variant)
                                                            : mat.tint);
        // Season and weather on the surface.
        if (look.snow > 0 && normal.z() > 0.35f) {
          float cover = 0;
          switch (mat.surface) {
            case Surface::kGround:
            case Surface::kSidewalk:
            case Surface::kRoof:
              cover = look.snow;
              break;
            case Surface::kHedge:
              cover = 0.6f * look.snow;
              break;
            case Surface::kRoad:
              cover = 0.5f * look.snow;
              break;
            default:
              cover = 0.4f * look.snow;
          }
          const float n = ValueNoise(point.x() * 0.8f, point.y() * 0.8f, 77u);
          cover *= Smoothstep(0.15f, 0.45f, n * 0.6f + cover * 0.6f);
          const Rgb snow = snow_white * (0.85f + 0.2f * Luminance(albedo));
          albedo = Mix(albedo, mat.surface == Surface::kRoad ? Rgb{0.55f, 0.55f, 0.57f} : snow, cover);
        }
        if (look.wet_road && mat.surface == Surface::kRoad) albedo = albedo * 0.6f;
        // Light: sky dome ambient, sun with shadows.
        Rgb light = look.ambient * (0.65f + 0.35f * std::max(normal.z(), -0.5f));
        const float lambert = normal.dot(look.towards_sun);
        if (lambert > 0 && (look.sun.r + look.sun.g + look.sun.b) > 0) {
          const float lit = look.shadows ? shadows.Lit(point) : 1.0f;
          light = light + look.sun * (lambert * lit);
        }
        colour = albedo * light;
        if (look.wet_road && mat.surface == Surface::kRoad) {
          colour = colour + look.sky_horizon * (0.12f * (1.0f - cos_view));
        }
        const float fog = std::exp(-dist * look.haze_per_metre);
        colour = Mix(look.haze, colour, fog);
        if (obj.role == ObjectRole::kOccluder) {
          out->mask[idx] = 255;
          ++masked;
        }
      }
      colour = colour * look.white_balance * look.exposure;
      std::uint8_t* px = &out->rgb[idx * 3];
      px[0] = tone(colour.r);
      px[1] = tone(colour.g);
      px[2] = tone(colour.b);
    }
  }
  out->occlusion = static_cast<double>(masked) / (static_cast<double>(W) * H);
}

}  // namespace proca::synth
