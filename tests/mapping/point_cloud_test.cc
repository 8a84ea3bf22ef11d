#include "mapping/point_cloud.h"

#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "core/input_error.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

// Points on a 10 x 10 x 10 m grid far from the origin (float precision in
// PCL must not matter), and images along a line.
ReferenceMap GridMap() {
  ReferenceMap m;
  m.cameras.push_back({"c0", Camera(CameraModel::kPinhole, 100, 100, {50, 50, 50, 50})});
  const Eigen::Vector3d base(400000.0, 4500000.0, 250.0);
  for (int x = 0; x < 10; ++x) {
    for (int y = 0; y < 10; ++y) {
      for (int z = 0; z < 10; ++z) {
        MapPoint p;
        p.xyz = base + Eigen::Vector3d(x, y, z);
        p.rgb = {static_cast<std::uint8_t>(x * 20), 100, 200};
        m.points.push_back(p);
      }
    }
  }
  for (int i = 0; i < 20; ++i) {
    MapImage im;
    im.name = "img" + std::to_string(i);
    im.pose = Pose::FromCenter(Eigen::Quaterniond::Identity(), base + Eigen::Vector3d(i, -5, 1.5));
    m.images.push_back(im);
  }
  return m;
}

TEST(MapSpatialIndexTest, RadiusQueriesMatchBruteForce) {
  const ReferenceMap m = GridMap();
  const MapSpatialIndex index(m);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2, 12);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d c = m.points.front().xyz + Eigen::Vector3d(u(rng), u(rng), u(rng));
    const double r = 2.5;
    std::vector<std::size_t> expected;
    for (std::size_t i = 0; i < m.points.size(); ++i) {
      if ((m.points[i].xyz - c).norm() <= r - 1e-4) expected.push_back(i);
    }
    std::vector<std::size_t> got = index.PointsWithin(c, r);
    // Nearest first.
    for (std::size_t k = 1; k < got.size(); ++k) {
      EXPECT_LE((m.points[got[k - 1]].xyz - c).norm(), (m.points[got[k]].xyz - c).norm() + 1e-4);
    }
    std::sort(got.begin(), got.end());
    for (std::size_t i : expected) EXPECT_TRUE(std::binary_search(got.begin(), got.end(), i)) << i;
    EXPECT_LE(got.size(), expected.size() + 10);  // only boundary ties may differ
  }
  const std::vector<std::size_t> near = index.ImagesWithin(m.images[7].pose.Center(), 1.5);
  ASSERT_EQ(near.size(), 3u);  // images 6, 7, 8
  EXPECT_EQ(near[0], 7u);
  EXPECT_TRUE(MapSpatialIndex(ReferenceMap{}).PointsWithin(Eigen::Vector3d::Zero(), 5).empty());
}

TEST(PointCloudExportTest, WritesAllPointsOrOnePerVoxel) {
  testing::TempDir dir;
  const ReferenceMap m = GridMap();
  EXPECT_EQ(ExportPointCloudPly(m, dir / "all.ply"), 1000u);
  // 2 m voxels on a 1 m grid: 5 x 5 x 5 cells.
  PointCloudExport voxels;
  voxels.voxel_m = 2.0;
  EXPECT_EQ(ExportPointCloudPly(m, dir / "voxel.ply", voxels), 125u);
  std::ifstream in(dir / "all.ply", std::ios::binary);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "ply");
  while (std::getline(in, line) && line != "end_header") {
  }
  double xyz[3];
  in.read(reinterpret_cast<char*>(xyz), sizeof(xyz));
  EXPECT_NEAR(xyz[0], 400000.0, 1e-3);  // absolute coordinates, full precision
  EXPECT_NEAR(xyz[1], 4500000.0, 1e-3);
}

// A 1 m grid with strays far off it: the removal keeps the grid and drops
// the strays, and the export writes what it keeps.
TEST(PointCloudExportTest, OutlierRemovalDropsStraysAndKeepsTheGrid) {
  testing::TempDir dir;
  ReferenceMap m = GridMap();
  const Eigen::Vector3d base = m.points.front().xyz;
  for (const Eigen::Vector3d& far : {Eigen::Vector3d(30, 4, 4), Eigen::Vector3d(-25, 40, 3), Eigen::Vector3d(5, 5, 60)}) {
    MapPoint p;
    p.xyz = base + far;
    m.points.push_back(p);
  }
  const std::vector<std::size_t> kept = InlierPoints(m, OutlierRemoval{});
  ASSERT_EQ(kept.size(), 1000u);
  for (std::size_t i = 0; i < kept.size(); ++i) EXPECT_EQ(kept[i], i);
  PointCloudExport clean;
  clean.clean = OutlierRemoval{};
  EXPECT_EQ(ExportPointCloudPly(m, dir / "clean.ply", clean), 1000u);
  clean.voxel_m = 2.0;
  EXPECT_EQ(ExportPointCloudPly(m, dir / "clean-voxel.ply", clean), 125u);  // the strays' voxels are gone too
  // Fewer points than neighbours: nothing stands out.
  ReferenceMap few;
  few.points.assign(3, MapPoint{});
  EXPECT_EQ(InlierPoints(few, OutlierRemoval{}).size(), 3u);
  EXPECT_THROW(InlierPoints(m, OutlierRemoval{0, 2.0}), InputError);
  EXPECT_THROW(InlierPoints(m, OutlierRemoval{16, 0.0}), InputError);
}

}  // namespace
}  // namespace proca
