// Pose lists, one image per line:
//   CMU-Seasons ground truth   name qw qx qy qz cx cy cz   (camera centre)
//   visuallocalization.net     name qw qx qy qz tx ty tz   (translation)
// Both are world-to-camera with a Hamilton w x y z quaternion (docs/conventions.md).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geometry/pose.h"

namespace proca {

struct NamedPose {
  std::string name;
  Pose pose;
};

enum class PoseListKind {
  kCameraCenter,  // CMU-Seasons ground-truth and camera-poses/ files
  kTranslation,   // visuallocalization.net submissions
};

// Throws InputError with file and line for a wrong field count, a
// non-numeric or non-finite value, a zero quaternion or a repeated name.
// Non-unit quaternions are normalised (logged at debug level).
std::vector<NamedPose> ReadPoseList(const std::filesystem::path& path, PoseListKind kind);
void WritePoseList(const std::filesystem::path& path, const std::vector<NamedPose>& poses,
                   PoseListKind kind);

inline std::vector<NamedPose> ReadCmuPoses(const std::filesystem::path& path) {
  return ReadPoseList(path, PoseListKind::kCameraCenter);
}
inline void WriteCmuPoses(const std::filesystem::path& path, const std::vector<NamedPose>& poses) {
  WritePoseList(path, poses, PoseListKind::kCameraCenter);
}
inline std::vector<NamedPose> ReadSubmission(const std::filesystem::path& path) {
  return ReadPoseList(path, PoseListKind::kTranslation);
}
// Names are written bare (without folders), as the benchmark server expects.
void WriteSubmission(const std::filesystem::path& path, const std::vector<NamedPose>& poses);
// The text WriteSubmission writes (`path` names the file in errors), and
// WritePoseList's, for writing it with other files as one output.
std::string SubmissionText(const std::filesystem::path& path, const std::vector<NamedPose>& poses);
std::string PoseListText(const std::filesystem::path& path, const std::vector<NamedPose>& poses, PoseListKind kind);

}  // namespace proca
