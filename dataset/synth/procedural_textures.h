// Procedural surface textures for the synthetic world, painted at a given
// density (texels per metre) so that they are rich in corners and blobs for
// SIFT: bricks and mortar, window frames, curtains, paving joints, lane
// markings, leaves.
#pragma once

#include <cstdint>

#include "dataset/synth/texture.h"

namespace proca::synth {

enum class FacadeStyle { kBrick, kPlaster, kGlassOffice, kSiding };

struct FacadeSpec {
  FacadeStyle style = FacadeStyle::kBrick;
  float width_m = 10, height_m = 10;
  float floor_height_m = 3.2f;
  bool shopfront = false;  // a ground floor of shop windows with a sign band
  bool door = true;
  Rgb base{0.6f, 0.3f, 0.2f};
  std::uint32_t seed = 0;
};

Canvas PaintFacade(const FacadeSpec& spec, float density);

// Tiles that wrap: (length along u, length along v) in metres.
Canvas PaintRoad(float length_m, float width_m, float parking_m, float density, std::uint32_t seed);
Canvas PaintPavers(float length_m, float width_m, float density, std::uint32_t seed);
Canvas PaintGrass(float size_m, float density, Rgb colour, std::uint32_t seed);
Canvas PaintGravel(float size_m, float density, std::uint32_t seed);
Canvas PaintBark(float size_m, float density, std::uint32_t seed);
// Leaves as luminance (near white); the material tint gives the season's colour.
Canvas PaintLeaves(float size_m, float density, std::uint32_t seed);
Canvas PaintRoofTiles(float size_m, float density, Rgb colour, std::uint32_t seed);
Canvas PaintPlainWall(float size_m, float density, Rgb colour, std::uint32_t seed);
Canvas PaintFence(float size_m, float density, std::uint32_t seed);
Canvas PaintSign(float width_m, float height_m, float density, std::uint32_t seed);
Canvas PaintMetal(float size_m, float density, std::uint32_t seed);
// Vehicle paint as luminance with panel lines; the tint is the body colour.
Canvas PaintVehicleBody(float size_m, float density, std::uint32_t seed);
Canvas PaintVehicleGlass(float size_m, float density, std::uint32_t seed);
Canvas PaintClothes(float size_m, float density, std::uint32_t seed);
// Grey speckle and blobs around 0.5 for the scene's detail texture.
Canvas PaintDetail(int size_px, std::uint32_t seed);

}  // namespace proca::synth
