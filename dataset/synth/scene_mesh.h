// The static scene mesh read back from scene.ply, and exact point-to-mesh
// distances through a uniform grid over the ground plane: how far a map's
// 3D points are from the true surfaces.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace proca::synth {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<std::int32_t, 3>> faces;
};

// Reads the binary PLY that `proca synth` writes (scene.ply). Throws
// InputError for another layout or a truncated file.
TriangleMesh ReadScenePly(const std::filesystem::path& path);

class MeshDistance {
 public:
  explicit MeshDistance(const TriangleMesh& mesh, float cell_m = 2.0f);
  // Distance from p to the nearest triangle, searching up to `max_m` away
  // horizontally; returns max_m when nothing is that close.
  double Distance(const Eigen::Vector3d& p, double max_m = 1.0) const;
  // Distance of every point, sorted ascending (for medians and quantiles).
  std::vector<double> SortedDistances(const std::vector<Eigen::Vector3d>& points, double max_m = 1.0) const;

 private:
  long long Key(int x, int y) const { return (static_cast<long long>(x) << 32) ^ static_cast<unsigned>(y); }
  const TriangleMesh& mesh_;
  float cell_;
  std::unordered_map<long long, std::vector<std::int32_t>> cells_;
};

}  // namespace proca::synth
