// A reference map, and queries localized against it, written for other
// tools: kapture (naver's format, v1.1, which kapture-localization reads)
// and a plain pose list as PoseNet / MapNet / DSAC*-style trainers take.
// Both are written into OUT.partial and renamed into place when complete;
// an existing OUT is refused, never replaced.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "geometry/camera.h"
#include "geometry/pose.h"
#include "mapping/map_store.h"

namespace proca {

// A localized query to export with the map.
struct ExportQuery {
  std::string name;             // as in the submission
  std::filesystem::path image;  // the file on disk
  std::string camera_key;       // its camera (CMU id, or the query name)
  Camera camera;
  Pose pose;  // world to camera
};

struct MapExportOptions {
  bool copy_images = false;  // copy instead of symbolic links (kapture's records_data)
};

// kapture: sensors/sensors.txt (a sensor per map camera, `map_<key>`, and
// per query camera, `query_<key>`), sensors/trajectories.txt (world to
// camera, as COLMAP), sensors/records_camera.txt and records_data/
// (mapping/NAME, query/NAME: the images, linked or copied; one timestamp
// per image), reconstruction/keypoints/RootSIFT and descriptors/RootSIFT
// (the map's keypoints as float32 x, y in COLMAP's pixel convention, and
// its uint8 RootSIFT descriptors), points3d.txt and observations.txt.
void WriteKapture(const ReferenceMap& map, const std::filesystem::path& map_images,
                  const std::vector<ExportQuery>& queries, const std::filesystem::path& out,
                  const MapExportOptions& options = {});

// The images of a kapture export and their world-to-camera poses, by path
// under records_data/ (to check an export, or to read one back). Throws
// InputError "FILE:LINE: ..." for a malformed file.
std::map<std::string, Pose> ReadKaptureImagePoses(const std::filesystem::path& kapture);

// list: OUT/reference.txt and OUT/query.txt, `image_path qw qx qy qz x y
// z` per image (the world-to-camera rotation as COLMAP's, the camera
// centre in the world frame; image paths absolute), and OUT/cameras.txt,
// `image_path MODEL W H params...` per image.
void WritePoseList(const ReferenceMap& map, const std::filesystem::path& map_images,
                   const std::vector<ExportQuery>& queries, const std::filesystem::path& out);

// A pose list read back: image path -> world-to-camera pose.
std::map<std::string, Pose> ReadPoseList(const std::filesystem::path& list);

}  // namespace proca
