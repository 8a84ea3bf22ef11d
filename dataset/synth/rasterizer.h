// Triangle rasterization for the synthetic world: a visibility buffer
// (which triangle of which object covers each pixel, and its depth) for a
// pinhole camera, and an orthographic depth map for sun shadows. Shading is
// a separate pass that re-intersects each pixel's ray with its triangle,
// which gives exact perspective-correct attributes.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "dataset/synth/scene.h"
#include "geometry/camera.h"
#include "geometry/pose.h"

namespace proca::synth {

// Pinhole camera, world-to-camera (x_cam = R * X + t), COLMAP pixel
// convention (pixel (i, j) covers [i, i+1) x [j, j+1), centre at +0.5).
struct RenderCamera {
  Eigen::Matrix3f rotation = Eigen::Matrix3f::Identity();
  Eigen::Vector3f translation = Eigen::Vector3f::Zero();
  float fx = 1, fy = 1, cx = 0, cy = 0;
  int width = 0, height = 0;
  float near_plane = 0.15f;

  // From a world-to-camera pose and a pinhole camera (distortion ignored:
  // the synthetic cameras are PINHOLE).
  static RenderCamera FromPose(const Pose& pose, const Camera& camera);

  Eigen::Vector3f Center() const { return -(rotation.transpose() * translation); }
  // World-space ray direction through a pixel centre (not normalised; z_cam = 1).
  Eigen::Vector3f RayDirection(int x, int y) const {
    return rotation.transpose() *
           Eigen::Vector3f((x + 0.5f - cx) / fx, (y + 0.5f - cy) / fy, 1.0f);
  }
};

inline constexpr std::uint32_t kNoObject = std::numeric_limits<std::uint32_t>::max();

struct VisibilityBuffer {
  int width = 0, height = 0;
  std::vector<float> depth;          // camera z; +inf where nothing was drawn
  std::vector<std::uint32_t> object;  // index into the draw list, or kNoObject
  std::vector<std::uint32_t> triangle;
  void Reset(int w, int h);
};

// Draws `objects` (world coordinates) into `buffer`; objects whose bounds
// are outside the view are skipped.
void RasterizeVisibility(const RenderCamera& camera, const std::vector<const SceneObject*>& objects,
                         VisibilityBuffer* buffer);

// Depth along the sun direction over a region, for shadow tests.
class ShadowMap {
 public:
  ShadowMap() = default;
  // `towards_sun` is a unit vector; `region` bounds what receives shadows;
  // `resolution` in metres per texel.
  ShadowMap(const Eigen::Vector3f& towards_sun, const Eigen::AlignedBox3f& region, float resolution,
            const std::vector<const SceneObject*>& casters);
  bool empty() const { return width_ == 0; }
  // 1 = fully lit, 0 = in shadow; bilinear percentage-closer filtering.
  float Lit(const Eigen::Vector3f& point) const;

 private:
  Eigen::Vector3f u_axis_ = Eigen::Vector3f::UnitX(), v_axis_ = Eigen::Vector3f::UnitY();
  Eigen::Vector3f towards_sun_ = Eigen::Vector3f::UnitZ();
  float u0_ = 0, v0_ = 0, inv_res_ = 1, bias_ = 0.1f;
  int width_ = 0, height_ = 0;
  std::vector<float> height_along_sun_;  // max over casters of p . towards_sun
};

}  // namespace proca::synth
