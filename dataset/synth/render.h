// Shading: turns a visibility buffer into a photograph of the world under a
// condition's look (sun, sky, shadows, haze, foliage, snow, wet road,
// colour temperature and exposure), plus the dynamic-occluder mask.
#pragma once

#include <cstdint>
#include <vector>

#include "dataset/synth/conditions.h"
#include "dataset/synth/rasterizer.h"
#include "dataset/synth/scene.h"

namespace proca::synth {

struct RenderedImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;   // row-major, 3 bytes per pixel
  std::vector<std::uint8_t> mask;  // 255 where a dynamic occluder is seen
  double occlusion = 0;            // share of mask pixels
};

// Whether a tree crown of this variant is in leaf under `foliage`.
bool CrownInLeaf(Foliage foliage, float variant);

// `objects` is the draw list (static world, crowns in leaf, occluders).
// `scratch` is reused between calls to avoid allocations.
void RenderImage(const Scene& scene, const Look& look, const ShadowMap& shadows,
                 const std::vector<const SceneObject*>& objects, const RenderCamera& camera,
                 std::uint32_t sky_seed, VisibilityBuffer* scratch, RenderedImage* out);

}  // namespace proca::synth
