#include "dataset/synth/rasterizer.h"

#include <algorithm>
#include <cmath>

namespace proca::synth {
namespace {

// Screen-space vertex: x, y in pixels and a value that is linear in screen
// space and larger for closer surfaces (1/z for perspective, height along
// the sun for the shadow map).
struct ScreenVertex {
  float x, y, closeness;
};

// Calls write(px, py, closeness) for every pixel centre inside the triangle.
template <typename Write>
void RasterTriangle(const ScreenVertex& a, const ScreenVertex& b, const ScreenVertex& c, int width,
                    int height, Write&& write) {
  const float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  if (std::abs(area) < 1e-12f) return;
  const float inv_area = 1.0f / area;
  const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x, b.x, c.x}) - 0.5f)));
  const int x1 = std::min(width - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, c.x}) - 0.5f)));
  const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y, b.y, c.y}) - 0.5f)));
  const int y1 = std::min(height - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, c.y}) - 0.5f)));
  if (x0 > x1 || y0 > y1) return;
  // Edge functions, normalised so that inside means all three >= 0.
  const auto edge = [inv_area](const ScreenVertex& p, const ScreenVertex& q, float x, float y) {
    return ((q.x - p.x) * (y - p.y) - (q.y - p.y) * (x - p.x)) * inv_area;
  };
  const float dxa = -(c.y - b.y) * inv_area, dxb = -(a.y - c.y) * inv_area,
              dxc = -(b.y - a.y) * inv_area;
  for (int y = y0; y <= y1; ++y) {
    const float py = y + 0.5f, px0 = x0 + 0.5f;
    float wa = edge(b, c, px0, py), wb = edge(c, a, px0, py), wc = edge(a, b, px0, py);
    for (int x = x0; x <= x1; ++x) {
      if (wa >= 0 && wb >= 0 && wc >= 0) {
        write(x, y, wa * a.closeness + wb * b.closeness + wc * c.closeness);
      }
      wa += dxa;
      wb += dxb;
      wc += dxc;
    }
  }
}

bool BoxInFrustum(const RenderCamera& cam, const Eigen::AlignedBox3f& box) {
  // Conservative test of the 8 corners against the 4 side planes and the
  // near plane, in camera coordinates.
  const float tx = (cam.width - cam.cx) / cam.fx, lx = cam.cx / cam.fx;
  const float ty = (cam.height - cam.cy) / cam.fy, ly = cam.cy / cam.fy;
  int out_near = 0, out_left = 0, out_right = 0, out_top = 0, out_bottom = 0;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3f p = cam.rotation * box.corner(static_cast<Eigen::AlignedBox3f::CornerType>(i)) +
                              cam.translation;
    out_near += p.z() < cam.near_plane;
    out_left += p.x() < -lx * p.z();
    out_right += p.x() > tx * p.z();
    out_top += p.y() < -ly * p.z();
    out_bottom += p.y() > ty * p.z();
  }
  return out_near < 8 && out_left < 8 && out_right < 8 && out_top < 8 && out_bottom < 8;
}

}  // namespace

RenderCamera RenderCamera::FromPose(const Pose& pose, const Camera& cam) {
  RenderCamera rc;
  rc.rotation = pose.Rotation().cast<float>();
  rc.translation = pose.Translation().cast<float>();
  rc.fx = static_cast<float>(cam.FocalX());
  rc.fy = static_cast<float>(cam.FocalY());
  rc.cx = static_cast<float>(cam.PrincipalX());
  rc.cy = static_cast<float>(cam.PrincipalY());
  rc.width = cam.width();
  rc.height = cam.height();
  return rc;
}

void VisibilityBuffer::Reset(int w, int h) {
  width = w;
  height = h;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  depth.assign(n, std::numeric_limits<float>::infinity());
  object.assign(n, kNoObject);
  triangle.assign(n, 0);
}

void RasterizeVisibility(const RenderCamera& cam, const std::vector<const SceneObject*>& objects,
                         VisibilityBuffer* buffer) {
  buffer->Reset(cam.width, cam.height);
  std::vector<float> inv_depth(buffer->depth.size(), 0.0f);
  std::vector<Eigen::Vector3f> cam_points;
  for (std::size_t oi = 0; oi < objects.size(); ++oi) {
    const SceneObject& obj = *objects[oi];
    if (!BoxInFrustum(cam, obj.bounds)) continue;
    cam_points.resize(obj.mesh.positions.size());
    for (std::size_t i = 0; i < cam_points.size(); ++i) {
      cam_points[i] = cam.rotation * obj.mesh.positions[i] + cam.translation;
    }
    for (std::size_t ti = 0; ti < obj.mesh.triangles.size(); ++ti) {
      const Triangle& tri = obj.mesh.triangles[ti];
      Eigen::Vector3f poly[4];
      int n = 0;
      // Clip against the near plane (Sutherland-Hodgman, one plane).
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3f& p = cam_points[tri.v[k]];
        const Eigen::Vector3f& q = cam_points[tri.v[(k + 1) % 3]];
        const bool p_in = p.z() >= cam.near_plane, q_in = q.z() >= cam.near_plane;
        if (p_in) poly[n++] = p;
        if (p_in != q_in) {
          const float s = (cam.near_plane - p.z()) / (q.z() - p.z());
          poly[n++] = p + (q - p) * s;
        }
      }
      if (n < 3) continue;
      ScreenVertex sv[4];
      for (int k = 0; k < n; ++k) {
        const float iz = 1.0f / poly[k].z();
        sv[k] = {cam.fx * poly[k].x() * iz + cam.cx, cam.fy * poly[k].y() * iz + cam.cy, iz};
      }
      const auto write = [&](int x, int y, float iz) {
        const std::size_t idx = static_cast<std::size_t>(y) * cam.width + x;
        if (iz > inv_depth[idx]) {
          inv_depth[idx] = iz;
          buffer->object[idx] = static_cast<std::uint32_t>(oi);
          buffer->triangle[idx] = static_cast<std::uint32_t>(ti);
        }
      };
      RasterTriangle(sv[0], sv[1], sv[2], cam.width, cam.height, write);
      if (n == 4) RasterTriangle(sv[0], sv[2], sv[3], cam.width, cam.height, write);
    }
  }
  for (std::size_t i = 0; i < inv_depth.size(); ++i) {
    if (inv_depth[i] > 0) buffer->depth[i] = 1.0f / inv_depth[i];
  }
}

ShadowMap::ShadowMap(const Eigen::Vector3f& towards_sun, const Eigen::AlignedBox3f& region,
                     float resolution, const std::vector<const SceneObject*>& casters)
    : towards_sun_(towards_sun.normalized()), inv_res_(1.0f / resolution) {
  const Eigen::Vector3f helper =
      std::abs(towards_sun_.z()) < 0.9f ? Eigen::Vector3f::UnitZ() : Eigen::Vector3f::UnitX();
  u_axis_ = towards_sun_.cross(helper).normalized();
  v_axis_ = towards_sun_.cross(u_axis_).normalized();
  // Extent: the receiving region's corners in light space.
  float umin = 1e30f, umax = -1e30f, vmin = 1e30f, vmax = -1e30f;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3f c = region.corner(static_cast<Eigen::AlignedBox3f::CornerType>(i));
    umin = std::min(umin, c.dot(u_axis_));
    umax = std::max(umax, c.dot(u_axis_));
    vmin = std::min(vmin, c.dot(v_axis_));
    vmax = std::max(vmax, c.dot(v_axis_));
  }
  u0_ = umin;
  v0_ = vmin;
  width_ = std::max(1, static_cast<int>(std::ceil((umax - umin) * inv_res_)) + 1);
  height_ = std::max(1, static_cast<int>(std::ceil((vmax - vmin) * inv_res_)) + 1);
  bias_ = 1.5f * resolution + 0.03f;
  height_along_sun_.assign(static_cast<std::size_t>(width_) * height_, -1e30f);
  for (const SceneObject* obj : casters) {
    if (!obj->casts_shadow) continue;
    std::vector<ScreenVertex> sv(obj->mesh.positions.size());
    for (std::size_t i = 0; i < sv.size(); ++i) {
      const Eigen::Vector3f& p = obj->mesh.positions[i];
      sv[i] = {(p.dot(u_axis_) - u0_) * inv_res_, (p.dot(v_axis_) - v0_) * inv_res_,
               p.dot(towards_sun_)};
    }
    for (const Triangle& tri : obj->mesh.triangles) {
      RasterTriangle(sv[tri.v[0]], sv[tri.v[1]], sv[tri.v[2]], width_, height_,
                     [&](int x, int y, float h) {
                       float& cell = height_along_sun_[static_cast<std::size_t>(y) * width_ + x];
                       cell = std::max(cell, h);
                     });
    }
  }
}

float ShadowMap::Lit(const Eigen::Vector3f& point) const {
  if (empty()) return 1.0f;
  const float u = (point.dot(u_axis_) - u0_) * inv_res_ - 0.5f;
  const float v = (point.dot(v_axis_) - v0_) * inv_res_ - 0.5f;
  const float h = point.dot(towards_sun_) + bias_;
  const int x = static_cast<int>(std::floor(u)), y = static_cast<int>(std::floor(v));
  const float tx = u - x, ty = v - y;
  const auto lit = [&](int xi, int yi) -> float {
    if (xi < 0 || yi < 0 || xi >= width_ || yi >= height_) return 1.0f;
    return h >= height_along_sun_[static_cast<std::size_t>(yi) * width_ + xi] ? 1.0f : 0.0f;
  };
  return (lit(x, y) * (1 - tx) + lit(x + 1, y) * tx) * (1 - ty) +
         (lit(x, y + 1) * (1 - tx) + lit(x + 1, y + 1) * tx) * ty;
}

}  // namespace proca::synth
