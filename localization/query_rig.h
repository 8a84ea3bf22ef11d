// The cameras of a query rig and their places on it, read from a rig file
// or measured on the reference map, so that one frame's cameras can be
// localized together (rig_absolute_pose.h).
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "geometry/pose.h"
#include "mapping/map_store.h"

namespace proca {

struct QueryRig {
  std::map<std::string, Pose> cam_from_rig;  // by camera id ("c0"): x_cam = R x_rig + t
  int frames_measured = 0;                   // map frames it was measured on; 0 for a rig file
};

// One line per camera, `camera_id qw qx qy qz tx ty tz`: its pose relative
// to the rig, usually the first camera's frame (whose line is then the
// identity). Errors name FILE:LINE.
QueryRig ReadRigFile(const std::filesystem::path& path);

// Measured on the map's reference images: per frame (CMU names sharing a
// timestamp) that holds the map's first camera and another, that camera's
// pose relative to the first; averaged over the frames. The rig frame is
// the first camera's. Throws InputError when no frame holds two cameras.
QueryRig MeasureRig(const ReferenceMap& map);

}  // namespace proca
