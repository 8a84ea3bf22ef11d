// The synthetic benchmark against the real COLMAP 3.8: features, matches
// and triangulation with the ground-truth poses held fixed. Sub-pixel
// reprojection error means the poses, intrinsics and images agree.
#include <sqlite3.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include <gtest/gtest.h>

#include "eval/cmu_dataset.h"
#include "eval/synth/synth.h"
#include "mapping/colmap_model.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

namespace fs = std::filesystem;

struct DbImage {
  std::uint32_t id, camera_id;
  std::string name;
  int keypoints;
};

std::vector<DbImage> ReadDatabaseImages(const fs::path& db) {
  sqlite3* handle = nullptr;
  EXPECT_EQ(sqlite3_open_v2(db.c_str(), &handle, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  const char* sql =
      "SELECT images.image_id, images.camera_id, images.name, keypoints.rows FROM images "
      "JOIN keypoints ON keypoints.image_id = images.image_id";
  EXPECT_EQ(sqlite3_prepare_v2(handle, sql, -1, &stmt, nullptr), SQLITE_OK);
  std::vector<DbImage> out;
  while (sqlite3_step(stmt) == SQLITE_ROW) {
    out.push_back({static_cast<std::uint32_t>(sqlite3_column_int64(stmt, 0)),
                   static_cast<std::uint32_t>(sqlite3_column_int64(stmt, 1)),
                   reinterpret_cast<const char*>(sqlite3_column_text(stmt, 2)), sqlite3_column_int(stmt, 3)});
  }
  sqlite3_finalize(stmt);
  sqlite3_close(handle);
  return out;
}

int Colmap(const std::string& args, const fs::path& log) {
  const std::string cmd = "colmap " + args + " > '" + log.string() + "' 2>&1";
  return std::system(cmd.c_str());
}

struct ColmapCheck {
  std::size_t images = 0, points = 0;
  int median_features = 0;
  double mean_track = 0, mean_error_px = 0;
};

// COLMAP feature extraction, sequential matching and point_triangulator
// with the ground-truth poses fixed, on one slice's reference images.
ColmapCheck CheckSliceWithColmap(const fs::path& dataset, int slice_number, const fs::path& work, int overlap) {
  ColmapCheck check;
  const CmuDataset ds = CmuDataset::Open(dataset);
  const CmuSlice& slice = ds.Slice(slice_number);
  const fs::path db = work / "database.db";
  fs::remove(db);
  EXPECT_EQ(Colmap("feature_extractor --database_path '" + db.string() + "' --image_path '" +
                       slice.DatabaseDir().string() +
                       "' --ImageReader.camera_model PINHOLE --SiftExtraction.use_gpu 0 "
                       "--SiftExtraction.num_threads 2",
                   work / "extract.log"),
            0)
      << "colmap feature_extractor failed (is colmap installed? scripts/install-deps.sh)";
  const std::vector<DbImage> images = ReadDatabaseImages(db);
  check.images = images.size();
  if (images.empty()) return check;
  std::vector<int> counts;
  for (const DbImage& im : images) counts.push_back(im.keypoints);
  std::sort(counts.begin(), counts.end());
  check.median_features = counts[counts.size() / 2];

  // The ground-truth poses as a COLMAP model, one camera row per image as
  // the extractor created them, with the true intrinsics.
  ColmapModel model;
  std::map<std::string, NamedPose> truth;
  for (const NamedPose& p : ds.DatabasePoses(slice_number)) truth.emplace(p.name, p);
  for (const DbImage& im : images) {
    model.cameras.emplace(im.camera_id, ds.CameraOfImage(im.name));
    ColmapImage ci;
    ci.id = im.id;
    ci.camera_id = im.camera_id;
    ci.name = im.name;
    ci.pose = truth.at(im.name).pose;
    model.images.emplace(ci.id, ci);
  }
  WriteColmapModel(work / "poses", model, ColmapModelFormat::kText);
  EXPECT_EQ(Colmap("sequential_matcher --database_path '" + db.string() +
                       "' --SiftMatching.use_gpu 0 --SiftMatching.num_threads 2 --SequentialMatching.overlap " +
                       std::to_string(overlap),
                   work / "match.log"),
            0);
  fs::remove_all(work / "triangulated");
  fs::create_directories(work / "triangulated");
  EXPECT_EQ(Colmap("point_triangulator --database_path '" + db.string() + "' --image_path '" +
                       slice.DatabaseDir().string() + "' --input_path '" + (work / "poses").string() +
                       "' --output_path '" + (work / "triangulated").string() + "' --clear_points 1",
                   work / "triangulate.log"),
            0);
  const ColmapModel out = ReadColmapModel(work / "triangulated");
  // Our own reprojection error through proca::Camera, not COLMAP's number.
  double sum = 0, track = 0;
  std::size_t n = 0;
  for (const auto& [id, p] : out.points3d) {
    track += static_cast<double>(p.track.size());
    for (const ColmapTrackElement& e : p.track) {
      const ColmapImage& im = out.images.at(e.image_id);
      const auto px = out.cameras.at(im.camera_id).Project(im.pose.Transform(p.xyz));
      EXPECT_TRUE(px.has_value());
      if (px) sum += (*px - im.points2d.at(e.point2d_idx)).norm();
      ++n;
    }
  }
  check.points = out.points3d.size();
  check.mean_track = out.points3d.empty() ? 0 : track / static_cast<double>(out.points3d.size());
  check.mean_error_px = n == 0 ? 1e9 : sum / static_cast<double>(n);
  std::cout << "slice " << slice_number << ": " << check.images << " images, median " << check.median_features
            << " SIFT features, " << check.points << " points, mean track " << check.mean_track
            << ", mean reprojection error " << check.mean_error_px << " px\n";
  return check;
}

TEST(SynthColmapTest, TinyReferenceTraversalTriangulatesBelowOnePixel) {
  testing::TempDir dir;
  SynthOptions o;
  o.preset = "tiny";
  o.seed = 3;
  o.out = dir / "tiny";
  RenderSyntheticBenchmark(o);
  const ColmapCheck c = CheckSliceWithColmap(o.out, 3, dir.path(), 10);
  EXPECT_EQ(c.images, 60u);
  EXPECT_GT(c.median_features, 250);  // at 256x192; the 512x384 target is checked below
  EXPECT_GT(c.points, 1000u);
  EXPECT_GT(c.mean_track, 2.5);
  EXPECT_LT(c.mean_error_px, 1.0);
}

// A measurement on a dataset you rendered, e.g. the small preset:
//   PROCA_SYNTH_DATASET=DIR PROCA_SYNTH_SLICES="4 10 20" synth_colmap_tests
// checks the targets at 512x384 (>= 1000 median features, < 1 px).
TEST(SynthColmapTest, GivenDatasetMeetsTheTargets) {
  const char* dataset = std::getenv("PROCA_SYNTH_DATASET");
  if (dataset == nullptr) GTEST_SKIP() << "set PROCA_SYNTH_DATASET to measure a rendered dataset";
  const char* slices_env = std::getenv("PROCA_SYNTH_SLICES");
  const char* overlap_env = std::getenv("PROCA_SYNTH_OVERLAP");
  std::istringstream slices(slices_env ? slices_env : "");
  for (int slice; slices >> slice;) {
    testing::TempDir dir;
    const ColmapCheck c = CheckSliceWithColmap(dataset, slice, dir.path(), overlap_env ? std::atoi(overlap_env) : 10);
    EXPECT_GE(c.median_features, 1000) << "slice " << slice;
    EXPECT_LT(c.mean_error_px, 1.0) << "slice " << slice;
  }
}

}  // namespace
}  // namespace proca
