// What a reference map is built from: the images, their cameras, and their
// known poses or GPS positions, read from a CMU-Seasons slice, a COLMAP
// model or a GPS list. Every reader checks the images it lists.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "geometry/camera.h"
#include "geometry/geodetic.h"
#include "geometry/pose.h"

namespace proca {

struct MapInputImage {
  std::string name;    // relative to MapInput::image_dir
  std::string camera;  // key into MapInput::cameras
  Pose pose;           // world to camera (known-pose maps)
  Eigen::Vector3d gps_enu = Eigen::Vector3d::Zero();  // GPS position in the ENU frame (GPS maps)
};

struct MapInput {
  std::filesystem::path image_dir;
  std::map<std::string, Camera> cameras;
  std::vector<MapInputImage> images;
  // GPS-only maps: no poses; COLMAP's incremental mapper reconstructs and
  // model_aligner brings the model into the ENU frame at this origin.
  std::optional<GeodeticPoint> gps_origin;
  bool HasPoses() const { return !gps_origin.has_value(); }
};

// A CMU-Seasons slice: database/ images, their ground-truth poses, the
// camera from each name. Throws InputError for a missing or empty image,
// or for an image on disk with no pose (naming it).
MapInput MapInputFromCmuSlice(const std::filesystem::path& dataset, int slice);
// A generic traversal: images in `image_dir` with poses from a COLMAP text
// or binary model (cameras, images; points3D may be absent or empty).
MapInput MapInputFromColmapModel(const std::filesystem::path& image_dir, const std::filesystem::path& model);
// An NVM_V3 model (VisualSfM; the original, rectified CMU-Seasons ships
// one per slice in 3D-models/): images in `image_dir` — the names as the
// model lists them (backslashes read as folders), or bare file names found
// in it — with the model's poses. Cameras from `intrinsics` when given, as
// for GPS below; without it each image's camera is a SIMPLE_PINHOLE of the
// model's focal length with the principal point at the image centre (the
// header's FixedK, a PINHOLE, where it has one), which VisualSfM assumes,
// and a model with radial distortion is refused (VisualSfM's distortion is
// not COLMAP's). Throws InputError naming the file.
MapInput MapInputFromNvm(const std::filesystem::path& image_dir, const std::filesystem::path& nvm,
                         const std::filesystem::path& intrinsics);
// GPS only: `gps` lines `name latitude longitude altitude` ('#' comments;
// names relative to image_dir, or bare file names found in it), cameras
// from `intrinsics` (`key MODEL W H params`: one line for all images, or
// CMU camera ids c0/c1 taken from the image names). The ENU origin is the
// first listed position. Throws InputError naming file and line.
MapInput MapInputFromGps(const std::filesystem::path& image_dir, const std::filesystem::path& gps,
                         const std::filesystem::path& intrinsics);

// Throws InputError naming the file for a listed image that is missing,
// empty, unreadable, cut short, of another size than its camera, or whose
// camera is not in `input.cameras`; and for an input without images.
void CheckMapInputImages(const MapInput& input);

}  // namespace proca
