// The Extended CMU-Seasons layout (docs/cmu-seasons.md), as the real dataset and
// `proca synth` write it:
//
//   ROOT/intrinsics.txt
//   ROOT/slice<N>/database/                         reference images
//   ROOT/slice<N>/query/                            query images
//   ROOT/slice<N>/ground-truth-database-images-slice<N>.txt
//   ROOT/slice<N>/test-images-slice<N>.txt          bare query names
//   ROOT/slice<N>/camera-poses/*.txt                query ground truth (some slices)
//   ROOT/slice<N>/sparse/, database<N>.db           COLMAP model of the reference
//
// Image names are img_<index>_c<0|1>_<timestamp>us.jpg.
//
// A PROCA training split (the authors' label file with its train<X>[O]
// folders) may carry the poses of its images beside the label file, in the
// ground-truth format, under bare names: kTrainingPosesFile.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "dataset/pose_list_io.h"
#include "geometry/camera.h"

namespace proca {

enum class Area { kUrban, kSuburban, kPark };

inline constexpr const char* kTrainingPosesFile = "ground-truth-training-images.txt";

std::string_view AreaName(Area area);  // "Urban", "Suburban", "Park"
// Urban 2-8, suburban 9-17, park 18-25; InputError for anything else.
Area AreaOfSlice(int slice);

struct CmuImageName {
  std::int64_t index = 0;       // the 5-digit frame number
  std::string camera_id;        // "c0" or "c1"
  std::int64_t timestamp_us = 0;
};
// Parses img_<index>_c<k>_<timestamp>us.<ext> (and the original CMU-Seasons'
// img_<index>_c<k>_<timestamp>us_rect.<ext>); folders in `name` are ignored.
// Throws InputError naming the image.
CmuImageName ParseCmuImageName(std::string_view name);
// The camera id, the third '_'-separated token ("c0").
std::string CameraIdOfImage(std::string_view name);

struct CmuSlice {
  int number = 0;
  Area area = Area::kUrban;
  std::filesystem::path dir;

  std::filesystem::path DatabaseDir() const { return dir / "database"; }
  std::filesystem::path QueryDir() const { return dir / "query"; }
  std::filesystem::path SparseDir() const { return dir / "sparse"; }
  std::filesystem::path CameraPosesDir() const { return dir / "camera-poses"; }
  std::filesystem::path GroundTruthFile() const;
  std::filesystem::path TestListFile() const;
  std::filesystem::path ColmapDatabaseFile() const;
};

class CmuDataset {
 public:
  // Reads intrinsics.txt and finds the slice<N> folders. Throws InputError if
  // the folder, intrinsics.txt or every slice is missing.
  static CmuDataset Open(const std::filesystem::path& root);

  const std::filesystem::path& root() const { return root_; }
  const std::map<std::string, Camera>& intrinsics() const { return intrinsics_; }
  std::vector<int> SliceNumbers() const;
  // Throws InputError listing the slices present.
  const CmuSlice& Slice(int number) const;

  // The camera of an image, from the camera id in its name.
  const Camera& CameraOfImage(std::string_view name) const;

  // Reference images with their ground-truth poses.
  std::vector<NamedPose> DatabasePoses(int slice) const;
  // Query image names, in file order.
  std::vector<std::string> TestImages(int slice) const;
  bool HasQueryPoses(int slice) const;
  // Query ground truth from camera-poses/*.txt (files in name order); empty
  // when the slice has none. A name in two files, or a file without poses,
  // is an error.
  std::vector<NamedPose> QueryPoses(int slice) const;

 private:
  std::filesystem::path root_;
  std::map<std::string, Camera> intrinsics_;
  std::map<int, CmuSlice> slices_;
};

}  // namespace proca
