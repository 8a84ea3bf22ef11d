#include "mapping/camera_rig.h"

#include <array>

#include "core/statistics.h"
#include "mapping/gps_adjustment.h"
#include "mapping/model_orientation.h"

namespace proca {

// The rig of `frame_of_image`: its links, its relative poses (`calibration`
// where given, else MeasureRig on the start poses) and, with `restart`,
// every linked image restarted from its frame's reference image.
CameraRig StartRig(const std::map<std::uint32_t, const ColmapImage*>& source,
             const std::map<std::string, std::string>& frame_of_image,
             const std::map<std::uint32_t, Pose>& calibration, bool restart,
             std::map<std::uint32_t, BundlePose>* poses) {
  std::map<std::string, std::map<std::uint32_t, std::uint32_t>> frames;  // key -> camera -> image
  std::vector<RigImage> images;
  for (const auto& [id, im] : source) {
    const auto f = frame_of_image.find(im->name);
    if (f == frame_of_image.end()) continue;
    frames[f->second][im->camera_id] = id;
    images.push_back({f->second, im->camera_id, poses->at(id).ToPose()});
  }
  std::map<std::uint32_t, Pose> measured = MeasureRig(images);
  for (const auto& [cam, pose] : calibration) {
    if (measured.count(cam)) measured.at(cam) = pose;
  }
  // The links: every image of a non-reference camera to its frame's
  // reference image.
  const std::uint32_t reference = ReferenceCamera(frames);
  CameraRig rig;
  for (const auto& [key, cams] : frames) {
    const auto ref = cams.find(reference);
    if (ref == cams.end()) continue;
    for (const auto& [cam, id] : cams) {
      if (cam != reference) rig.links.push_back({ref->second, id, cam});
    }
  }
  for (const auto& [cam, pose] : measured) {
    const Eigen::Quaterniond& qr = pose.Quaternion();
    const Eigen::Vector3d offset = -(qr.conjugate() * pose.Translation());  // b's centre in a's frame
    rig.cameras.emplace(cam, RigPose{{qr.w(), qr.x(), qr.y(), qr.z()}, {offset.x(), offset.y(), offset.z()}});
  }
  // With `restart`, every linked image restarts from its frame's reference
  // image and the rig: a camera whose part of the model is turned or
  // scattered gets the other's track.
  if (!restart) return rig;
  for (const RigLink& l : rig.links) {
    const Pose pa = poses->at(l.reference).ToPose();
    const Pose& rel = measured.at(l.camera);
    const Eigen::Quaterniond qb = (rel.Quaternion() * pa.Quaternion()).normalized();
    const Eigen::Vector3d tb = rel.Quaternion() * pa.Translation() + rel.Translation();
    poses->at(l.image) = {{qb.w(), qb.x(), qb.y(), qb.z()}, {tb.x(), tb.y(), tb.z()}};
  }
  return rig;
}

std::map<std::uint32_t, Pose> MeasureRig(const std::vector<RigImage>& images) {
  std::map<std::string, std::map<std::uint32_t, const Pose*>> frames;
  for (const RigImage& im : images) frames[im.frame][im.camera] = &im.pose;
  const std::uint32_t reference = ReferenceCamera(frames);
  std::map<std::uint32_t, Eigen::Matrix3d> sums;
  std::map<std::uint32_t, std::array<std::vector<double>, 3>> offsets;
  for (const auto& [key, cams] : frames) {
    const auto ref = cams.find(reference);
    if (ref == cams.end()) continue;
    const Pose& a = *ref->second;
    for (const auto& [cam, b] : cams) {
      if (cam == reference) continue;
      auto [it, fresh] = sums.emplace(cam, Eigen::Matrix3d::Zero());
      it->second += b->Rotation() * a.Rotation().transpose();
      const Eigen::Vector3d seen = a.Rotation() * (b->Center() - a.Center());
      for (int k = 0; k < 3; ++k) offsets[cam][k].push_back(seen[k]);
    }
  }
  std::map<std::uint32_t, Pose> out;
  for (const auto& [cam, sum] : sums) {
    const Eigen::Matrix3d r = NearestRotation(sum);
    const auto& samples = offsets.at(cam);
    const Eigen::Vector3d offset(Median(samples[0]), Median(samples[1]), Median(samples[2]));
    out.emplace(cam, Pose(Eigen::Quaterniond(r), -r * offset));  // x_b = R x_a + t, b's centre at `offset`
  }
  return out;
}

}  // namespace proca
