// COLMAP 3.8's database.db through SQLite: the cameras and images proca
// puts there before feature extraction (so that ids and intrinsics are
// ours), and the keypoints and descriptors COLMAP extracts.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geometry/camera.h"
#include "mapping/two_view_geometry.h"

struct sqlite3;

namespace proca {

struct ColmapDbImage {
  std::uint32_t id = 0;
  std::string name;
  std::uint32_t camera_id = 0;
};

class ColmapDatabase {
 public:
  // Opens an existing database (COLMAP creates it with `database_creator`).
  // Throws InputError naming the file.
  static ColmapDatabase Open(const std::filesystem::path& path, bool read_only);
  ~ColmapDatabase();
  ColmapDatabase(ColmapDatabase&&) noexcept;
  ColmapDatabase& operator=(ColmapDatabase&&) noexcept;

  // Known intrinsics (prior_focal_length = 1), with a fixed id.
  void AddCamera(std::uint32_t id, const Camera& camera);
  // An image with a fixed id; `prior_center` fills prior_tx/ty/tz for the
  // spatial matcher.
  void AddImage(std::uint32_t id, const std::string& name, std::uint32_t camera_id,
                const std::optional<Eigen::Vector3d>& prior_center);

  std::vector<ColmapDbImage> Images() const;
  // Removes an image and its keypoints, descriptors and matches.
  void DeleteImage(std::uint32_t id);
  std::size_t NumCameras() const;
  // Keypoints as COLMAP stores them (x, y in its pixel convention; the
  // affine shape columns are dropped). Empty when the image has none.
  std::vector<Eigen::Vector2f> Keypoints(std::uint32_t image_id) const;
  // RootSIFT descriptors, rows x 128 uint8.
  std::vector<std::uint8_t> Descriptors(std::uint32_t image_id, std::size_t* rows) const;
  std::size_t NumKeypoints(std::uint32_t image_id) const;
  const std::string& Path() const { return path_; }  // for messages
  // The matchers' verified pairs that kept inlier matches, by pair id.
  std::vector<TwoViewGeometry> TwoViewGeometries() const;

  void Begin();
  void Commit();

 private:
  ColmapDatabase(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
  void Exec(const std::string& sql) const;
  [[noreturn]] void Fail(const std::string& what) const;

  sqlite3* db_ = nullptr;
  std::string path_;
};

// COLMAP's pair id of two image ids: kColmapPairIdBase * smaller + larger.
inline constexpr std::uint64_t kColmapPairIdBase = 2147483647ull;
inline std::uint64_t ColmapPairId(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return kColmapPairIdBase * a + b;
}

}  // namespace proca
