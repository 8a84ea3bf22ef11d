// Camera lists, one camera per line: `key MODEL WIDTH HEIGHT params...`.
//   CMU-Seasons intrinsics.txt   key = camera id (c0, c1); '#' comments
//   hloc query lists             key = query image name
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "geometry/camera.h"

namespace proca {

class TextRecordReader;

// The camera in the current record of `reader`, fields 1.. holding
// `MODEL WIDTH HEIGHT params...` (field 0 is the record's key). Fails with
// the file and line for a wrong field count, an unknown model, a bad size or
// a bad number. Shared by every format that writes cameras this way.
Camera ParseCameraFields(const TextRecordReader& reader);

struct NamedCamera {
  std::string name;
  Camera camera;
};

// Throws InputError with file and line for a wrong field count, an unknown
// model (listing the known ones), a bad number or size, or a repeated key.
std::vector<NamedCamera> ReadCameraList(const std::filesystem::path& path);
void WriteCameraList(const std::filesystem::path& path, const std::vector<NamedCamera>& cameras,
                     const std::string& header_comment = "");

// intrinsics.txt as a map from camera id to camera.
std::map<std::string, Camera> ReadIntrinsics(const std::filesystem::path& path);
inline std::vector<NamedCamera> ReadQueryList(const std::filesystem::path& path) {
  return ReadCameraList(path);
}

}  // namespace proca
