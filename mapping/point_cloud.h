// The map's 3D points as a point cloud: a coloured PLY export in the map's
// frame (ENU for geo-tagged maps), optional voxel filtering, and PCL k-d
// tree radius queries (PCL stays behind this header) for "3D points near a position
// prior" and "reference images near a position".
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "mapping/map_store.h"

namespace proca {

// Writes the points as a binary PLY with colours (double coordinates);
// with voxel_m > 0 the cloud is first reduced to one point per voxel, the
// mean position and colour. Returns the number of points written. Atomic.
std::size_t ExportPointCloudPly(const ReferenceMap& map, const std::filesystem::path& path, double voxel_m = 0);

class MapSpatialIndex {
 public:
  explicit MapSpatialIndex(const ReferenceMap& map);
  ~MapSpatialIndex();
  MapSpatialIndex(MapSpatialIndex&&) noexcept;
  MapSpatialIndex& operator=(MapSpatialIndex&&) noexcept;

  // Indices into map.points / map.images (camera centres), nearest first.
  std::vector<std::size_t> PointsWithin(const Eigen::Vector3d& centre, double radius_m) const;
  std::vector<std::size_t> ImagesWithin(const Eigen::Vector3d& centre, double radius_m) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace proca
