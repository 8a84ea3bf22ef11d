// The static world as a binary little-endian PLY mesh (vertices, faces,
// per-face material colour), for checking a map's 3D points against the
// true surfaces.
#pragma once

#include <filesystem>

#include "dataset/synth/scene.h"

namespace proca::synth {

// Every kStatic object (buildings, ground, trunks, furniture); seasonal
// crowns and occluders are left out. Written atomically.
void WriteStaticScenePly(const std::filesystem::path& path, const Scene& scene);

}  // namespace proca::synth
