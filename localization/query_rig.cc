#include "localization/query_rig.h"

#include <vector>

#include "core/input_error.h"
#include "dataset/cmu_dataset.h"
#include "dataset/pose_list_io.h"

namespace proca {

QueryRig ReadRigFile(const std::filesystem::path& path) {
  QueryRig rig;
  for (const NamedPose& p : ReadSubmission(path)) rig.cam_from_rig.emplace(p.name, p.pose);
  if (rig.cam_from_rig.size() < 2) throw InputError::InFile(path.string(), "a rig needs at least two cameras");
  return rig;
}

QueryRig MeasureRig(const ReferenceMap& map) {
  if (map.cameras.empty()) throw InputError("the map has no cameras to measure a rig on");
  // Per frame (timestamp), the image of each map camera.
  std::map<std::int64_t, std::map<std::uint32_t, const MapImage*>> frames;
  for (const MapImage& im : map.images) {
    try {
      frames[ParseCmuImageName(im.name).timestamp_us][im.camera] = &im;
    } catch (const InputError&) {
      // Not a CMU name: no frame to pair it with.
    }
  }
  const std::uint32_t first = 0;
  struct Sum {
    Eigen::Vector4d q = Eigen::Vector4d::Zero();  // sign-aligned quaternion sum
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    int n = 0;
  };
  std::map<std::uint32_t, Sum> sums;
  int frames_with_rig = 0;
  for (const auto& [time, cams] : frames) {
    const auto reference = cams.find(first);
    if (reference == cams.end() || cams.size() < 2) continue;
    ++frames_with_rig;
    const Pose first_inverse = reference->second->pose.Inverse();
    for (const auto& [camera, image] : cams) {
      if (camera == first) continue;
      const Pose relative = image->pose * first_inverse;  // first camera -> this camera
      const Eigen::Quaterniond& q = relative.Quaternion();
      Eigen::Vector4d v(q.w(), q.x(), q.y(), q.z());
      Sum& s = sums[camera];
      if (s.n > 0 && v.dot(s.q) < 0) v = -v;
      s.q += v;
      s.t += relative.Translation();
      ++s.n;
    }
  }
  if (frames_with_rig == 0) {
    throw InputError(
        "no frame of the map holds two cameras (CMU names sharing a timestamp): no rig to measure; "
        "give --rig-file");
  }
  QueryRig rig;
  rig.frames_measured = frames_with_rig;
  rig.cam_from_rig.emplace(map.cameras[first].key, Pose());
  for (const auto& [camera, s] : sums) {
    const Eigen::Vector4d q = s.q.normalized();
    rig.cam_from_rig.emplace(map.cameras.at(camera).key,
                             Pose(Eigen::Quaterniond(q[0], q[1], q[2], q[3]), s.t / static_cast<double>(s.n)));
  }
  return rig;
}

}  // namespace proca
