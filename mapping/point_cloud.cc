#include "mapping/point_cloud.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>

#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "core/input_error.h"
#include "core/text_io.h"

namespace proca {
namespace {

// PCL stores float coordinates: maps far from their origin would lose
// precision, so clouds are built relative to the first point's position.
Eigen::Vector3d CloudOrigin(const ReferenceMap& map) {
  if (!map.points.empty()) return map.points.front().xyz;
  if (!map.images.empty()) return map.images.front().pose.Center();
  return Eigen::Vector3d::Zero();
}

pcl::PointCloud<pcl::PointXYZ>::Ptr CloudOf(const std::vector<Eigen::Vector3d>& xyz, const Eigen::Vector3d& origin) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(xyz.size());
  for (const Eigen::Vector3d& p : xyz) {
    const Eigen::Vector3f q = (p - origin).cast<float>();
    cloud->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
  }
  return cloud;
}

std::vector<std::size_t> Radius(const pcl::KdTreeFLANN<pcl::PointXYZ>& tree, bool empty, const Eigen::Vector3d& c,
                                const Eigen::Vector3d& origin, double r) {
  if (empty || !(r > 0)) return {};
  const Eigen::Vector3f q = (c - origin).cast<float>();
  std::vector<int> idx;
  std::vector<float> sq;
  tree.radiusSearch(pcl::PointXYZ(q.x(), q.y(), q.z()), r, idx, sq, 0);
  return std::vector<std::size_t>(idx.begin(), idx.end());  // PCL sorts by distance
}

}  // namespace

std::vector<std::size_t> InlierPoints(const ReferenceMap& map, const OutlierRemoval& removal) {
  if (removal.neighbours < 1 || !(removal.std_multiplier > 0)) {
    throw InputError("outlier removal needs at least 1 neighbour and a standard-deviation multiplier above 0");
  }
  std::vector<std::size_t> kept;
  // With no more points than neighbours every point's statistic is over the
  // whole cloud: nothing stands out, keep all.
  if (map.points.size() <= static_cast<std::size_t>(removal.neighbours)) {
    for (std::size_t i = 0; i < map.points.size(); ++i) kept.push_back(i);
    return kept;
  }
  std::vector<Eigen::Vector3d> xyz;
  for (const MapPoint& p : map.points) xyz.push_back(p.xyz);
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(CloudOf(xyz, CloudOrigin(map)));
  sor.setMeanK(removal.neighbours);
  sor.setStddevMulThresh(removal.std_multiplier);
  pcl::Indices inliers;
  sor.filter(inliers);
  for (const auto i : inliers) kept.push_back(static_cast<std::size_t>(i));
  std::sort(kept.begin(), kept.end());
  return kept;
}

std::size_t ExportPointCloudPly(const ReferenceMap& map, const std::filesystem::path& path,
                                const PointCloudExport& options) {
  const double voxel_m = options.voxel_m;
  if (voxel_m < 0) throw InputError("voxel size must not be negative");
  struct Out {
    Eigen::Vector3d xyz;
    std::array<std::uint8_t, 3> rgb;
  };
  std::vector<const MapPoint*> source;
  if (options.clean) {
    for (std::size_t i : InlierPoints(map, *options.clean)) source.push_back(&map.points[i]);
  } else {
    for (const MapPoint& p : map.points) source.push_back(&p);
  }
  std::vector<Out> points;
  if (voxel_m > 0) {
    // One point per occupied voxel: the mean position and colour. A hash
    // grid rather than PCL's VoxelGrid, whose integer voxel indices
    // overflow (and then silently return the input) for clouds with far
    // outliers and small voxels.
    struct Acc {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      Eigen::Vector3d rgb = Eigen::Vector3d::Zero();
      std::size_t n = 0;
    };
    std::map<std::array<long long, 3>, Acc> voxels;
    for (const MapPoint* point : source) {
      const MapPoint& p = *point;
      const std::array<long long, 3> key = {static_cast<long long>(std::floor(p.xyz.x() / voxel_m)),
                                            static_cast<long long>(std::floor(p.xyz.y() / voxel_m)),
                                            static_cast<long long>(std::floor(p.xyz.z() / voxel_m))};
      Acc& a = voxels[key];
      a.sum += p.xyz;
      a.rgb += Eigen::Vector3d(p.rgb[0], p.rgb[1], p.rgb[2]);
      ++a.n;
    }
    for (const auto& [key, a] : voxels) {
      const Eigen::Vector3d c = a.rgb / static_cast<double>(a.n);
      points.push_back({a.sum / static_cast<double>(a.n),
                        {static_cast<std::uint8_t>(std::lround(c.x())), static_cast<std::uint8_t>(std::lround(c.y())),
                         static_cast<std::uint8_t>(std::lround(c.z()))}});
    }
  } else {
    for (const MapPoint* p : source) points.push_back({p->xyz, p->rgb});
  }
  std::ostringstream out(std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\n"
      << "comment proca map points" << (map.enu_origin ? ", ENU metres" : ", map frame metres") << "\n"
      << "element vertex " << points.size() << "\n"
      << "property double x\nproperty double y\nproperty double z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  for (const Out& p : points) {
    out.write(reinterpret_cast<const char*>(p.xyz.data()), 3 * sizeof(double));
    out.write(reinterpret_cast<const char*>(p.rgb.data()), 3);
  }
  WriteFileAtomically(path, out.str());
  return points.size();
}

struct MapSpatialIndex::Impl {
  Eigen::Vector3d origin;
  pcl::KdTreeFLANN<pcl::PointXYZ> points, images;
  bool no_points = true, no_images = true;
};

MapSpatialIndex::MapSpatialIndex(const ReferenceMap& map) : impl_(std::make_unique<Impl>()) {
  impl_->origin = CloudOrigin(map);
  std::vector<Eigen::Vector3d> p, c;
  for (const MapPoint& pt : map.points) p.push_back(pt.xyz);
  for (const MapImage& im : map.images) c.push_back(im.pose.Center());
  impl_->no_points = p.empty();
  impl_->no_images = c.empty();
  if (!p.empty()) impl_->points.setInputCloud(CloudOf(p, impl_->origin));
  if (!c.empty()) impl_->images.setInputCloud(CloudOf(c, impl_->origin));
}
MapSpatialIndex::~MapSpatialIndex() = default;
MapSpatialIndex::MapSpatialIndex(MapSpatialIndex&&) noexcept = default;
MapSpatialIndex& MapSpatialIndex::operator=(MapSpatialIndex&&) noexcept = default;

std::vector<std::size_t> MapSpatialIndex::PointsWithin(const Eigen::Vector3d& centre, double r) const {
  return Radius(impl_->points, impl_->no_points, centre, impl_->origin, r);
}
std::vector<std::size_t> MapSpatialIndex::ImagesWithin(const Eigen::Vector3d& centre, double r) const {
  return Radius(impl_->images, impl_->no_images, centre, impl_->origin, r);
}

}  // namespace proca
