// The map's 3D points as a point cloud: a coloured PLY export in the map's
// frame (ENU for geo-tagged maps), optional outlier removal and voxel
// filtering, and PCL k-d
// tree radius queries (PCL stays behind this header) for "3D points near a position
// prior" and "reference images near a position".
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "mapping/map_store.h"

namespace proca {

// Statistical outlier removal (PCL's StatisticalOutlierRemoval): a point is
// kept when its mean distance to its `neighbours` nearest points is at most
// the cloud's mean of that distance plus `std_multiplier` standard
// deviations. Triangulation leaves such strays (points at the end of long,
// thin rays); a map that keeps them shows a haze in front of every facade.
struct OutlierRemoval {
  int neighbours = 16;
  double std_multiplier = 2.0;
};

// Indices into map.points of the points the removal keeps, ascending.
// Throws InputError for neighbours < 1 or a multiplier that is not > 0.
std::vector<std::size_t> InlierPoints(const ReferenceMap& map, const OutlierRemoval& removal);

struct PointCloudExport {
  double voxel_m = 0;                    // > 0: one point per voxel, the mean position and colour
  std::optional<OutlierRemoval> clean;   // outliers removed first, before the voxels
};

// Writes the points as a binary PLY with colours (double coordinates),
// after the optional outlier removal and voxel reduction. Returns the
// number of points written. Atomic.
std::size_t ExportPointCloudPly(const ReferenceMap& map, const std::filesystem::path& path,
                                const PointCloudExport& options = {});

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
