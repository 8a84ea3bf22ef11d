#include "dataset/pose_list_io.h"

#include <cmath>
#include <sstream>
#include <unordered_set>

#include <spdlog/spdlog.h>

#include "core/input_error.h"
#include "core/text_io.h"

namespace proca {
namespace {

constexpr const char* kCenterFormat = "name qw qx qy qz cx cy cz";
constexpr const char* kTranslationFormat = "name qw qx qy qz tx ty tz";

void CheckWritableName(const std::filesystem::path& path, const std::string& name) {
  if (name.empty() || name.find_first_of(" \t\r\n") != std::string::npos) {
    throw InputError::InFile(path.string(),
                             "image name '" + name + "' is empty or contains whitespace");
  }
}

}  // namespace

std::vector<NamedPose> ReadPoseList(const std::filesystem::path& path, PoseListKind kind) {
  const bool center = kind == PoseListKind::kCameraCenter;
  const char* format = center ? kCenterFormat : kTranslationFormat;
  TextRecordReader reader(path);
  std::vector<NamedPose> poses;
  std::unordered_set<std::string> seen;
  while (reader.Next()) {
    reader.ExpectFields(8, format);
    if (!IsValidUtf8(reader.Field(0))) reader.Fail("the name is not valid UTF-8");
    const Eigen::Quaterniond q(reader.Double(1, "qw"), reader.Double(2, "qx"),
                               reader.Double(3, "qy"), reader.Double(4, "qz"));
    const Eigen::Vector3d v(reader.Metres(5, center ? "cx" : "tx"),
                            reader.Metres(6, center ? "cy" : "ty"),
                            reader.Metres(7, center ? "cz" : "tz"));
    const double norm = q.norm();
    if (!(norm > 1e-12)) reader.Fail("zero quaternion");
    if (std::abs(norm - 1.0) > 1e-6) {
      spdlog::debug("{}:{}: quaternion norm {} normalised to 1", reader.Path(),
                    reader.LineNumber(), norm);
    }
    std::string name(reader.Field(0));
    if (!seen.insert(name).second) reader.Fail("image '" + name + "' listed twice");
    poses.push_back({std::move(name), center ? Pose::FromCenter(q, v) : Pose(q, v)});
  }
  return poses;
}

std::string PoseListText(const std::filesystem::path& path, const std::vector<NamedPose>& poses,
                         PoseListKind kind) {
  const bool center = kind == PoseListKind::kCameraCenter;
  std::ostringstream out;
  for (const NamedPose& p : poses) {
    CheckWritableName(path, p.name);
    const Eigen::Quaterniond& q = p.pose.Quaternion();
    const Eigen::Vector3d v = center ? p.pose.Center() : p.pose.Translation();
    if (!q.coeffs().allFinite() || !v.allFinite()) {
      throw InputError::InFile(path.string(), "pose of '" + p.name + "' is not finite");
    }
    out << p.name << ' ' << FormatDouble(q.w()) << ' ' << FormatDouble(q.x()) << ' '
        << FormatDouble(q.y()) << ' ' << FormatDouble(q.z()) << ' ' << FormatDouble(v.x()) << ' '
        << FormatDouble(v.y()) << ' ' << FormatDouble(v.z()) << '\n';
  }
  return out.str();
}

void WritePoseList(const std::filesystem::path& path, const std::vector<NamedPose>& poses, PoseListKind kind) {
  WriteFileAtomically(path, PoseListText(path, poses, kind));
}

std::string SubmissionText(const std::filesystem::path& path, const std::vector<NamedPose>& poses) {
  std::vector<NamedPose> bare;
  bare.reserve(poses.size());
  std::unordered_set<std::string> seen;
  for (const NamedPose& p : poses) {
    std::string name = std::filesystem::path(p.name).filename().string();
    if (!seen.insert(name).second) {
      throw InputError::InFile(path.string(), "image name '" + name +
                                                  "' occurs twice once folders are removed");
    }
    bare.push_back({std::move(name), p.pose});
  }
  return PoseListText(path, bare, PoseListKind::kTranslation);
}

void WriteSubmission(const std::filesystem::path& path, const std::vector<NamedPose>& poses) {
  WriteFileAtomically(path, SubmissionText(path, poses));
}

}  // namespace proca
