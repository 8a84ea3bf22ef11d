#include "localization/map_candidates.h"

#include <algorithm>
#include <cmath>

#include "core/input_error.h"

namespace proca {

CandidateFeatures CandidateFeaturesOf(const ReferenceMap& map, std::uint32_t image) {
  if (image >= map.images.size()) {
    throw InputError("candidate image " + std::to_string(image) + " is not in the map (" +
                     std::to_string(map.images.size()) + " images)");
  }
  const MapImage& im = map.images[image];
  CandidateFeatures c;
  c.image = image;
  for (std::size_t k = 0; k < im.point_of_keypoint.size(); ++k) {
    const std::int32_t p = im.point_of_keypoint[k];
    if (p == kNoMapPoint) continue;
    c.descriptors.insert(c.descriptors.end(), im.descriptors.begin() + static_cast<std::ptrdiff_t>(k * kDescriptorSize),
                         im.descriptors.begin() + static_cast<std::ptrdiff_t>((k + 1) * kDescriptorSize));
    c.point_ids.push_back(p);
    c.points.push_back(map.points[static_cast<std::size_t>(p)].xyz);
  }
  return c;
}

std::vector<std::uint32_t> OracleCandidates(const ReferenceMap& map, const Pose& truth, const OracleOptions& options) {
  const Eigen::Vector3d centre = truth.Center();
  const Eigen::Vector3d view = truth.Rotation().row(2).transpose();  // camera z axis in the world
  const double min_cos = std::cos(options.max_view_angle_deg * M_PI / 180);
  std::vector<std::pair<double, std::uint32_t>> ranked;
  for (std::uint32_t i = 0; i < map.images.size(); ++i) {
    const MapImage& im = map.images[i];
    if (options.camera && im.camera != *options.camera) continue;
    if (im.pose.Rotation().row(2).dot(view.transpose()) < min_cos) continue;
    ranked.emplace_back((im.pose.Center() - centre).norm(), i);
  }
  const std::size_t k = std::min<std::size_t>(ranked.size(), static_cast<std::size_t>(std::max(0, options.k)));
  std::partial_sort(ranked.begin(), ranked.begin() + static_cast<std::ptrdiff_t>(k), ranked.end());
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < k; ++i) out.push_back(ranked[i].second);
  return out;
}

}  // namespace proca
