#include "dataset/synth/scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

namespace proca::synth {

void Mesh::AddQuad(const Eigen::Vector3f& p0, const Eigen::Vector3f& p1, const Eigen::Vector3f& p2,
                   const Eigen::Vector3f& p3, const Eigen::Vector2f& t0, const Eigen::Vector2f& t1,
                   const Eigen::Vector2f& t2, const Eigen::Vector2f& t3, int material) {
  const auto base = static_cast<std::uint32_t>(positions.size());
  positions.insert(positions.end(), {p0, p1, p2, p3});
  uvs.insert(uvs.end(), {t0, t1, t2, t3});
  const auto m = static_cast<std::uint16_t>(material);
  triangles.push_back({{base, base + 1, base + 2}, m});
  triangles.push_back({{base, base + 2, base + 3}, m});
}

void Mesh::AddBox(const Eigen::Vector3f& bottom_centre, float yaw, float half_length,
                  float half_width, float height, const int face_materials[6]) {
  const Eigen::Vector3f ax(std::cos(yaw), std::sin(yaw), 0);
  const Eigen::Vector3f ay(-std::sin(yaw), std::cos(yaw), 0);
  const Eigen::Vector3f az(0, 0, 1);
  const auto corner = [&](float sx, float sy, float sz) -> Eigen::Vector3f {
    return bottom_centre + ax * (sx * half_length) + ay * (sy * half_width) + az * (sz * height);
  };
  const float L = 2 * half_length, W = 2 * half_width, H = height;
  using V2 = Eigen::Vector2f;
  // +x face (front end), seen from +x: left is +y.
  if (face_materials[0] >= 0)
    AddQuad(corner(1, -1, 0), corner(1, 1, 0), corner(1, 1, 1), corner(1, -1, 1), V2(0, H), V2(W, H),
            V2(W, 0), V2(0, 0), face_materials[0]);
  if (face_materials[1] >= 0)
    AddQuad(corner(-1, 1, 0), corner(-1, -1, 0), corner(-1, -1, 1), corner(-1, 1, 1), V2(0, H),
            V2(W, H), V2(W, 0), V2(0, 0), face_materials[1]);
  if (face_materials[2] >= 0)
    AddQuad(corner(1, 1, 0), corner(-1, 1, 0), corner(-1, 1, 1), corner(1, 1, 1), V2(0, H), V2(L, H),
            V2(L, 0), V2(0, 0), face_materials[2]);
  if (face_materials[3] >= 0)
    AddQuad(corner(-1, -1, 0), corner(1, -1, 0), corner(1, -1, 1), corner(-1, -1, 1), V2(0, H),
            V2(L, H), V2(L, 0), V2(0, 0), face_materials[3]);
  if (face_materials[4] >= 0)
    AddQuad(corner(-1, -1, 1), corner(1, -1, 1), corner(1, 1, 1), corner(-1, 1, 1), V2(0, 0),
            V2(L, 0), V2(L, W), V2(0, W), face_materials[4]);
  if (face_materials[5] >= 0)
    AddQuad(corner(-1, 1, 0), corner(1, 1, 0), corner(1, -1, 0), corner(-1, -1, 0), V2(0, 0),
            V2(L, 0), V2(L, W), V2(0, W), face_materials[5]);
}

void Mesh::AddEllipsoid(const Eigen::Vector3f& centre, const Eigen::Vector3f& radii,
                        int subdivisions, int material, float phase) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<Eigen::Vector3f> v = {{-1, t, 0}, {1, t, 0},  {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t},  {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    const auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      mid.emplace(key, static_cast<int>(v.size()) - 1);
      return static_cast<int>(v.size()) - 1;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& tri : f) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]),
                c = midpoint(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    f = std::move(next);
  }
  // Per-triangle vertices so the spherical texture mapping has no seam
  // across the triangle (u is unwrapped within each face).
  const float mean_r = (radii.x() + radii.y() + radii.z()) / 3;
  for (const auto& tri : f) {
    const auto base = static_cast<std::uint32_t>(positions.size());
    float us[3];
    for (int k = 0; k < 3; ++k) us[k] = std::atan2(v[tri[k]].y(), v[tri[k]].x());
    for (int k = 1; k < 3; ++k) {
      if (us[k] - us[0] > static_cast<float>(M_PI)) us[k] -= 2 * static_cast<float>(M_PI);
      if (us[k] - us[0] < -static_cast<float>(M_PI)) us[k] += 2 * static_cast<float>(M_PI);
    }
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& n = v[tri[k]];
      positions.push_back(centre + n.cwiseProduct(radii));
      uvs.emplace_back((us[k] + phase) * mean_r, std::acos(std::clamp(n.z(), -1.0f, 1.0f)) * mean_r);
    }
    triangles.push_back({{base, base + 1, base + 2}, static_cast<std::uint16_t>(material)});
  }
}

void Mesh::Append(const Mesh& other, const Eigen::Affine3f& transform) {
  const auto base = static_cast<std::uint32_t>(positions.size());
  for (const auto& p : other.positions) positions.push_back(transform * p);
  uvs.insert(uvs.end(), other.uvs.begin(), other.uvs.end());
  for (Triangle t : other.triangles) {
    for (auto& i : t.v) i += base;
    triangles.push_back(t);
  }
}

Eigen::AlignedBox3f Mesh::Bounds() const {
  Eigen::AlignedBox3f box;
  for (const auto& p : positions) box.extend(p);
  return box;
}

int Scene::AddTexture(Texture texture) {
  textures.push_back(std::move(texture));
  return static_cast<int>(textures.size()) - 1;
}

int Scene::AddMaterial(const Material& material) {
  materials.push_back(material);
  return static_cast<int>(materials.size()) - 1;
}

}  // namespace proca::synth
