// The synthetic world as triangles: meshes with per-triangle materials,
// grouped into objects that can be culled, hidden by season (tree crowns)
// or marked as dynamic occluders (vehicles, pedestrians) for the masks.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dataset/synth/texture.h"

namespace proca::synth {

// What a surface is, for the condition-dependent parts of shading.
enum class Surface : std::uint8_t {
  kGround,    // grass, soil, lawn: snow-covered in winter
  kRoad,      // asphalt: wet under overcast, slushy in snow
  kSidewalk,  // paving: snow-covered
  kWall,      // facades, fences
  kRoof,      // snow on top
  kBark,
  kFoliage,   // crowns: tint by season
  kHedge,     // evergreen
  kVehicle,
  kPerson,
  kMetal,     // poles, signs, benches
};

struct Material {
  int texture = -1;
  float texels_per_metre = 50;
  Rgb tint{1, 1, 1};
  Surface surface = Surface::kWall;
  // Strength of the scene's fine detail texture, which keeps surfaces seen
  // from close by (road, kerbs, vehicles) textured below the base texel.
  float detail = 0.35f;
};

struct Triangle {
  std::uint32_t v[3];
  std::uint16_t material;
};

struct Mesh {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector2f> uvs;  // texture coordinates in metres
  std::vector<Triangle> triangles;

  // A planar quad p0 p1 p2 p3 (counter-clockwise seen from the front) with
  // texture coordinates in metres.
  void AddQuad(const Eigen::Vector3f& p0, const Eigen::Vector3f& p1, const Eigen::Vector3f& p2,
               const Eigen::Vector3f& p3, const Eigen::Vector2f& t0, const Eigen::Vector2f& t1,
               const Eigen::Vector2f& t2, const Eigen::Vector2f& t3, int material);
  // An oriented box: centre of its bottom face, half sizes along its own x
  // (length), y (width), full height z; yaw about world z. Each face gets
  // its own material from `face_materials` (+x, -x, +y, -y, top, bottom;
  // negative = face omitted).
  void AddBox(const Eigen::Vector3f& bottom_centre, float yaw, float half_length,
              float half_width, float height, const int face_materials[6]);
  // An ellipsoid (subdivided icosahedron) with spherical texture mapping.
  void AddEllipsoid(const Eigen::Vector3f& centre, const Eigen::Vector3f& radii, int subdivisions,
                    int material, float phase);
  void Append(const Mesh& other, const Eigen::Affine3f& transform);
  Eigen::AlignedBox3f Bounds() const;
};

enum class ObjectRole : std::uint8_t {
  kStatic,
  kCrown,     // a tree's foliage: hidden when bare, tinted by season
  kOccluder,  // a vehicle or pedestrian: in the occlusion mask
};

struct SceneObject {
  Mesh mesh;
  Eigen::AlignedBox3f bounds;
  ObjectRole role = ObjectRole::kStatic;
  float variant = 0;  // per-object random in [0, 1): autumn colour, bare or not
  bool casts_shadow = true;
};

struct Scene {
  int detail_texture = -1;  // grey, mean 0.5, sampled at 4x a material's density
  std::vector<Texture> textures;
  std::vector<Material> materials;
  std::vector<SceneObject> objects;  // static world, world coordinates

  int AddTexture(Texture texture);
  int AddMaterial(const Material& material);
};

}  // namespace proca::synth
