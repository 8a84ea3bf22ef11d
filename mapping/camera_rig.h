// A rigid camera rig in the GPS adjustment (gps_adjustment.h): which image
// is tied to which, and each camera's pose relative to the rig's reference
// camera. Private to mapping/.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "geometry/pose.h"
#include "mapping/bundle_state.h"
#include "mapping/colmap_model.h"

namespace proca {

// The rig's reference camera: the lowest camera id among frames (key ->
// camera -> anything) that hold two cameras.
template <typename V>
std::uint32_t ReferenceCamera(const std::map<std::string, std::map<std::uint32_t, V>>& frames) {
  std::uint32_t reference = std::numeric_limits<std::uint32_t>::max();
  for (const auto& [key, cams] : frames) {
    if (cams.size() >= 2) reference = std::min(reference, cams.begin()->first);
  }
  return reference;
}

// A rigid rig: per frame, the reference camera's image (the lowest camera
// id among frames holding two cameras) and the others', and per other camera
// its pose relative to the reference camera.
struct RigLink {
  std::uint32_t reference, image, camera;
};
struct RigPose {
  double q[4];
  double t[3];  // the offset R_a (C_b - C_a)
};
struct CameraRig {
  std::vector<RigLink> links;
  std::map<std::uint32_t, RigPose> cameras;
};

// The rig of `frame_of_image`: its links, its relative poses (`calibration`
// where given, else MeasureRig on the start poses) and, with `restart`,
// every linked image restarted from its frame's reference image.
CameraRig StartRig(const std::map<std::uint32_t, const ColmapImage*>& source,
             const std::map<std::string, std::string>& frame_of_image,
             const std::map<std::uint32_t, Pose>& calibration, bool restart,
             std::map<std::uint32_t, BundlePose>* poses);

}  // namespace proca
