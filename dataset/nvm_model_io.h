// The reference poses of a VisualSfM NVM model (NVM_V3), the format the
// original, rectified CMU-Seasons ships its per-slice 3D models in
// (3D-models/*.nvm). Each camera line is `name focal qw qx qy qz cx cy cz
// radial 0`: the rotation world to camera as a quaternion (w first), the
// camera centre in the world, VisualSfM's one-parameter radial distortion.
// Only the first model's cameras are read: proca triangulates its own
// points from these poses.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "geometry/pose.h"

namespace proca {

struct NvmCamera {
  std::string name;  // as listed (may hold a folder)
  double focal_px = 0;
  Pose pose;          // world to camera
  double radial = 0;  // VisualSfM's: applied to measured points, not COLMAP's k1
};

struct NvmModel {
  // The header's shared calibration, `NVM_V3 FixedK fx cx fy cy r`: fx, cx,
  // fy, cy in that order, as the header lists them.
  std::optional<std::array<double, 4>> fixed_k;
  std::vector<NvmCamera> cameras;
};

// Throws InputError naming file and line: not NVM_V3 (NVM_V3_R9T, the
// rotation-matrix variant, is refused by name), a camera count that is not
// a whole number or is followed by fewer camera lines, a camera line without
// its 11 fields, a focal length that is not positive, a zero quaternion, a
// name listed twice, or no cameras.
NvmModel ReadNvmModel(const std::filesystem::path& path);

}  // namespace proca
