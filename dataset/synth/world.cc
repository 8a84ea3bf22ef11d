#include "dataset/synth/world.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/parallel_for.h"
#include "core/random.h"
#include "dataset/synth/procedural_textures.h"

namespace proca::synth {
namespace {

constexpr double kLeadIn = 45;        // metres of route before the first section
constexpr double kGap = 50;           // between sections
constexpr double kContentMargin = 30; // roadside content beyond a section's ends
constexpr float kGroundExtent = 60;   // lateral extent of the ground strips
constexpr double kChunk = 20;         // ground and furniture objects per 20 m

using V3 = Eigen::Vector3f;
using V2 = Eigen::Vector2f;

V3 Lift(const Eigen::Vector2d& p, float z) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), z};
}

// Shared materials, created once.
struct Palette {
  int road, pavers, kerb, gravel, bark, leaves, hedge, fence, metal, dark_metal;
  int grass_urban, grass_suburban, grass_park, lawn;
  std::vector<int> roofs, walls, signs;
};

class WorldBuilder {
 public:
  WorldBuilder(World* world, std::uint64_t seed, float density, int threads)
      : w_(*world), seed_(seed), density_(density), threads_(threads), rng_(seed, 30) {}

  void Build() {
    MakePalette();
    MakeOccluderMaterials();
    LayOutSections();
    MakeGround();
    for (const Section& sec : w_.sections) PopulateSection(sec);
    PaintFacades();
    for (SceneObject& o : w_.scene.objects) o.bounds = o.mesh.Bounds();
  }

 private:
  int Tex(const Canvas& c) { return w_.scene.AddTexture(Texture(c)); }
  int Mat(int texture, Surface surface, Rgb tint = {1, 1, 1}, float density = -1) {
    return w_.scene.AddMaterial({texture, density > 0 ? density : density_, tint, surface});
  }
  std::uint32_t Seed() { return static_cast<std::uint32_t>(rng_.Next()); }
  // A colour drawn channel by channel (red first) between `lo` and `hi`.
  Rgb UniformRgb(const std::array<double, 3>& lo, const std::array<double, 3>& hi) {
    Rgb c;
    c.r = static_cast<float>(rng_.Uniform(lo[0], hi[0]));
    c.g = static_cast<float>(rng_.Uniform(lo[1], hi[1]));
    c.b = static_cast<float>(rng_.Uniform(lo[2], hi[2]));
    return c;
  }

  void MakePalette() {
    const float d = density_;
    w_.scene.detail_texture = Tex(PaintDetail(256, Seed()));
    p_.road = Mat(Tex(PaintRoad(40, 2 * kRoadHalfWidth, kParkingWidth, d, Seed())), Surface::kRoad);
    p_.pavers = Mat(Tex(PaintPavers(24, 6, d, Seed())), Surface::kSidewalk);
    p_.kerb = Mat(Tex(PaintPlainWall(4, d, {0.7f, 0.69f, 0.66f}, Seed())), Surface::kSidewalk);
    p_.gravel = Mat(Tex(PaintGravel(8, d, Seed())), Surface::kGround);
    p_.bark = Mat(Tex(PaintBark(4, d, Seed())), Surface::kBark);
    p_.leaves = Mat(Tex(PaintLeaves(6, d, Seed())), Surface::kFoliage);
    p_.hedge = Mat(Tex(PaintLeaves(4, d, Seed())), Surface::kHedge, {0.22f, 0.38f, 0.16f});
    p_.fence = Mat(Tex(PaintFence(4, d, Seed())), Surface::kWall);
    p_.metal = Mat(Tex(PaintMetal(2, d, Seed())), Surface::kMetal);
    p_.dark_metal = Mat(Tex(PaintMetal(2, d, Seed())), Surface::kMetal, {0.35f, 0.35f, 0.38f});
    // Ground at half density: it is seen at grazing angles.
    const float gd = d * 0.6f;
    p_.grass_urban = Mat(Tex(PaintGrass(20, gd, {0.36f, 0.40f, 0.22f}, Seed())), Surface::kGround, {1, 1, 1}, gd);
    p_.grass_suburban = Mat(Tex(PaintGrass(20, gd, {0.30f, 0.48f, 0.20f}, Seed())), Surface::kGround, {1, 1, 1}, gd);
    p_.grass_park = Mat(Tex(PaintGrass(20, gd, {0.28f, 0.44f, 0.18f}, Seed())), Surface::kGround, {1, 1, 1}, gd);
    p_.lawn = Mat(Tex(PaintGrass(20, gd, {0.34f, 0.52f, 0.22f}, Seed())), Surface::kGround, {1, 1, 1}, gd);
    for (Rgb c : {Rgb{0.55f, 0.22f, 0.16f}, Rgb{0.32f, 0.30f, 0.30f}, Rgb{0.42f, 0.28f, 0.2f}}) {
      p_.roofs.push_back(Mat(Tex(PaintRoofTiles(6, d, c, Seed())), Surface::kRoof));
    }
    for (Rgb c : {Rgb{0.7f, 0.66f, 0.58f}, Rgb{0.55f, 0.5f, 0.45f}, Rgb{0.8f, 0.78f, 0.72f},
                  Rgb{0.5f, 0.35f, 0.28f}}) {
      p_.walls.push_back(Mat(Tex(PaintPlainWall(8, d, c, Seed())), Surface::kWall));
    }
    for (int k = 0; k < 24; ++k) {
      p_.signs.push_back(Mat(Tex(PaintSign(1.0f, 0.7f, d * 1.5f, Seed())), Surface::kMetal, {1, 1, 1}, d * 1.5f));
    }
  }

  void MakeOccluderMaterials() {
    const int body = Tex(PaintVehicleBody(3, density_, Seed()));
    for (Rgb c : {Rgb{0.85f, 0.85f, 0.85f}, Rgb{0.1f, 0.1f, 0.12f}, Rgb{0.6f, 0.08f, 0.08f},
                  Rgb{0.1f, 0.2f, 0.5f}, Rgb{0.55f, 0.56f, 0.58f}, Rgb{0.2f, 0.35f, 0.25f},
                  Rgb{0.9f, 0.75f, 0.2f}, Rgb{0.35f, 0.25f, 0.2f}, Rgb{0.95f, 0.95f, 0.92f},
                  Rgb{0.3f, 0.32f, 0.36f}}) {
      w_.occluders.body.push_back(Mat(body, Surface::kVehicle, c));
    }
    w_.occluders.glass = Mat(Tex(PaintVehicleGlass(2, density_, Seed())), Surface::kVehicle);
    w_.scene.materials[w_.occluders.glass].detail = 0.1f;
    w_.occluders.tyre = Mat(Tex(PaintMetal(1, density_, Seed())), Surface::kVehicle, {0.15f, 0.15f, 0.15f});
    w_.occluders.light = Mat(Tex(PaintPlainWall(1, density_, {0.95f, 0.9f, 0.8f}, Seed())), Surface::kVehicle);
    for (int k = 0; k < 8; ++k) {
      w_.occluders.clothes.push_back(Mat(Tex(PaintClothes(1.8f, density_, Seed())), Surface::kPerson));
    }
  }

  void LayOutSections() {
    double s = kLeadIn;
    for (Section& sec : w_.sections) {
      sec.s0 = s;
      sec.s1 = s + sec.length_m;
      s = sec.s1 + kGap;
    }
    w_.route = Route::Generate(s + kLeadIn, seed_);
  }

  const Section& SectionAt(double s) const {
    const Section* best = &w_.sections.front();
    double best_d = 1e30;
    for (const Section& sec : w_.sections) {
      const double d = s < sec.s0 ? sec.s0 - s : (s > sec.s1 ? s - sec.s1 : 0);
      if (d < best_d) {
        best_d = d;
        best = &sec;
      }
    }
    return *best;
  }

  // Road, kerbs, sidewalks and the ground beyond, as strips along the route.
  void MakeGround() {
    const double len = w_.route.length();
    for (double c0 = 0; c0 < len; c0 += kChunk) {
      SceneObject obj;
      const double c1 = std::min(len, c0 + kChunk);
      for (double s = c0; s < c1 - 1e-6; s += 2.0) {
        const double sa = s, sb = std::min(c1, s + 2.0);
        const Area area = SectionAt(0.5 * (sa + sb)).area;
        const float walk = area == Area::kUrban ? 3.6f : 2.0f;
        const int outer = area == Area::kUrban ? p_.grass_urban
                          : area == Area::kSuburban ? p_.lawn : p_.grass_park;
        const int walk_mat = area == Area::kPark ? p_.gravel : p_.pavers;
        const auto strip = [&](float l0, float l1, float z0, float z1, int mat, float v_offset) {
          const V3 a = Lift(w_.route.Offset(sa, l0), z0), b = Lift(w_.route.Offset(sb, l0), z0);
          const V3 c = Lift(w_.route.Offset(sb, l1), z1), d = Lift(w_.route.Offset(sa, l1), z1);
          const float ua = static_cast<float>(sa), ub = static_cast<float>(sb);
          // A vertical strip (the kerb face) is textured by height instead.
          const float v0 = l0 == l1 ? z0 : l0 + v_offset, v1 = l0 == l1 ? z1 : l1 + v_offset;
          obj.mesh.AddQuad(a, b, c, d, V2(ua, v0), V2(ub, v0), V2(ub, v1), V2(ua, v1), mat);
        };
        strip(-kRoadHalfWidth, kRoadHalfWidth, 0, 0, p_.road, kRoadHalfWidth);
        for (float side : {1.0f, -1.0f}) {
          const float r = kRoadHalfWidth, k = kKerbHeight;
          // Kerb face, sidewalk, ground beyond (drawn from inner to outer).
          strip(side * r, side * r, 0, k, p_.kerb, 0);
          strip(side * r, side * (r + walk), k, k, walk_mat, 0);
          strip(side * (r + walk), side * kGroundExtent, k, k, outer, 0);
        }
      }
      w_.scene.objects.push_back(std::move(obj));
    }
  }

  void PopulateSection(const Section& sec) {
    const double a = sec.s0 - kContentMargin, b = sec.s1 + kContentMargin;
    for (float side : {1.0f, -1.0f}) {
      switch (sec.area) {
        case Area::kUrban:
          Buildings(a, b, side);
          StreetTrees(a, b, side, 0.5);
          break;
        case Area::kSuburban:
          Houses(a, b, side);
          break;
        case Area::kPark:
          Park(a, b, side);
          break;
      }
      Furniture(a, b, side, sec.area);
    }
  }

  // Reserves a texture slot for a facade painted later, in parallel.
  int FacadeMaterial(const FacadeSpec& spec) {
    const int tex = w_.scene.AddTexture(Texture());
    facades_.push_back({tex, spec});
    return Mat(tex, Surface::kWall);
  }

  void AddBuilding(double s, double lateral, float width, float depth, float height,
                   const FacadeSpec& spec, bool pitched, float side) {
    const Eigen::Vector2d centre2 = w_.route.Offset(s, lateral + side * depth / 2);
    const float yaw = static_cast<float>(w_.route.Heading(s));
    const int facade = FacadeMaterial(spec);
    const int wall = p_.walls[rng_.Int(0, static_cast<int>(p_.walls.size()) - 1)];
    const int roof = p_.roofs[rng_.Int(0, static_cast<int>(p_.roofs.size()) - 1)];
    // The road-facing face is -y (local) on the left side, +y on the right.
    int faces[6] = {wall, wall, side > 0 ? wall : facade, side > 0 ? facade : wall,
                    pitched ? -1 : roof, -1};
    SceneObject obj;
    obj.mesh.AddBox(Lift(centre2, kKerbHeight), yaw, width / 2, depth / 2, height, faces);
    if (pitched) {
      // A gable roof along the building's length, overhanging a little.
      const float rh = static_cast<float>(rng_.Uniform(2.0, 3.2));
      const V3 fwd(std::cos(yaw), std::sin(yaw), 0), left(-std::sin(yaw), std::cos(yaw), 0);
      const V3 base = Lift(centre2, kKerbHeight + height);
      const float hl = width / 2 + 0.3f, hw = depth / 2 + 0.4f;
      const V3 ridge_a = base - fwd * hl + V3(0, 0, rh), ridge_b = base + fwd * hl + V3(0, 0, rh);
      const float slope = std::sqrt(hw * hw + rh * rh);
      for (float sgn : {1.0f, -1.0f}) {
        const V3 e0 = base - fwd * hl + left * (sgn * hw) - V3(0, 0, 0.2f);
        const V3 e1 = base + fwd * hl + left * (sgn * hw) - V3(0, 0, 0.2f);
        obj.mesh.AddQuad(e0, e1, ridge_b, ridge_a, V2(0, slope), V2(2 * hl, slope), V2(2 * hl, 0),
                         V2(0, 0), roof);
      }
      // Gable ends.
      for (float sgn : {1.0f, -1.0f}) {
        const V3 c = base + fwd * (sgn * width / 2);
        const auto tri_base = static_cast<std::uint32_t>(obj.mesh.positions.size());
        obj.mesh.positions.insert(obj.mesh.positions.end(),
                                  {c + left * (depth / 2), c - left * (depth / 2), c + V3(0, 0, rh)});
        obj.mesh.uvs.insert(obj.mesh.uvs.end(), {V2(0, rh), V2(depth, rh), V2(depth / 2, 0)});
        obj.mesh.triangles.push_back({{tri_base, tri_base + 1, tri_base + 2}, static_cast<std::uint16_t>(wall)});
      }
    }
    w_.scene.objects.push_back(std::move(obj));
  }

  void Buildings(double a, double b, float side) {
    double s = a + rng_.Uniform(0, 4);
    while (s < b) {
      const float width = static_cast<float>(rng_.Uniform(8, 22));
      const float height = static_cast<float>(rng_.Uniform(7, 24));
      FacadeSpec spec;
      const double r = rng_.Unit();
      spec.style = r < 0.4 ? FacadeStyle::kBrick : (r < 0.72 ? FacadeStyle::kPlaster : FacadeStyle::kGlassOffice);
      spec.width_m = width;
      spec.height_m = height;
      spec.floor_height_m = static_cast<float>(rng_.Uniform(3.0, 3.8));
      spec.shopfront = rng_.Chance(0.55);
      spec.door = !spec.shopfront || rng_.Chance(0.5);
      spec.base = spec.style == FacadeStyle::kBrick ? UniformRgb({0.45, 0.2, 0.12}, {0.7, 0.35, 0.25})
                                                    : UniformRgb({0.5, 0.5, 0.4}, {0.9, 0.85, 0.8});
      spec.seed = Seed();
      const double lateral = side * (kRoadHalfWidth + 3.6 + rng_.Uniform(0.2, 1.5));
      AddBuilding(s + width / 2, lateral, width, static_cast<float>(rng_.Uniform(10, 16)), height, spec,
                  false, side);
      s += width + (rng_.Chance(0.3) ? rng_.Uniform(1.5, 4) : 0.05);
    }
  }

  void Houses(double a, double b, float side) {
    double s = a + rng_.Uniform(0, 6);
    while (s < b) {
      const float lot = static_cast<float>(rng_.Uniform(16, 24));
      const float width = static_cast<float>(rng_.Uniform(8.5, 12.5));
      FacadeSpec spec;
      spec.style = rng_.Chance(0.65) ? FacadeStyle::kSiding : FacadeStyle::kBrick;
      spec.width_m = width;
      spec.height_m = static_cast<float>(rng_.Uniform(5.2, 6.8));
      spec.floor_height_m = spec.height_m / 2;
      spec.base = spec.style == FacadeStyle::kSiding ? UniformRgb({0.5, 0.5, 0.45}, {0.95, 0.92, 0.9})
                                                     : Rgb{0.55f, 0.28f, 0.2f};
      spec.seed = Seed();
      const float setback = static_cast<float>(rng_.Uniform(13, 20));
      const double centre = s + lot / 2;
      AddBuilding(centre, side * setback, width, static_cast<float>(rng_.Uniform(8, 11)), spec.height_m,
                  spec, true, side);
      // Front boundary: hedge or picket fence, with a gap for the driveway.
      const double drive = centre + side * (width / 2 + 2.0);
      const double gap0 = std::min(drive, centre + (width / 2 + 2.0)) - 1.5;
      const bool hedge = rng_.Chance(0.5);
      for (const auto& [f0, f1] : {std::pair<double, double>{s + 0.5, gap0}, {gap0 + 3.5, s + lot - 0.5}}) {
        if (f1 - f0 < 1) continue;
        if (hedge) {
          Hedge(f0, f1, side * (kRoadHalfWidth + 2.6f), 1.1f);
        } else {
          Fence(f0, f1, side * (kRoadHalfWidth + 2.4f), 1.0f);
        }
      }
      // Driveway.
      {
        SceneObject obj;
        const float l0 = side * (kRoadHalfWidth + 2.0f), l1 = side * (setback - 0.5f);
        const double d0 = gap0 + 0.2, d1 = gap0 + 3.3;
        const V3 p0 = Lift(w_.route.Offset(d0, l0), kKerbHeight + 0.02f), p1 = Lift(w_.route.Offset(d1, l0), kKerbHeight + 0.02f);
        const V3 p2 = Lift(w_.route.Offset(d1, l1), kKerbHeight + 0.02f), p3 = Lift(w_.route.Offset(d0, l1), kKerbHeight + 0.02f);
        obj.mesh.AddQuad(p0, p1, p2, p3, V2(0, 0), V2(3.1f, 0), V2(3.1f, std::abs(l1 - l0)), V2(0, std::abs(l1 - l0)),
                         rng_.Chance(0.5) ? p_.gravel : p_.pavers);
        obj.casts_shadow = false;
        w_.scene.objects.push_back(std::move(obj));
      }
      for (int k = 0; k < rng_.Int(1, 3); ++k) {
        Tree(s + rng_.Uniform(1, lot - 1), side * rng_.Uniform(kRoadHalfWidth + 4, setback - 2), 1.0);
      }
      s += lot;
    }
  }

  void Park(double a, double b, float side) {
    for (double s = a + rng_.Uniform(0, 5); s < b; s += rng_.Uniform(4, 9)) {
      Tree(s, side * rng_.Uniform(kRoadHalfWidth + 3.5, 38), rng_.Uniform(0.9, 1.4));
    }
    for (double s = a + rng_.Uniform(0, 5); s < b; s += rng_.Uniform(6, 14)) {
      Bush(s, side * rng_.Uniform(kRoadHalfWidth + 3, 20));
    }
    // A few pavilions or kiosks set back in the park.
    for (double s = a + rng_.Uniform(10, 40); s < b; s += rng_.Uniform(45, 90)) {
      FacadeSpec spec;
      spec.style = rng_.Chance(0.5) ? FacadeStyle::kPlaster : FacadeStyle::kBrick;
      spec.width_m = static_cast<float>(rng_.Uniform(6, 12));
      spec.height_m = static_cast<float>(rng_.Uniform(3.5, 5.5));
      spec.floor_height_m = spec.height_m;
      spec.base = {0.75f, 0.68f, 0.55f};
      spec.seed = Seed();
      AddBuilding(s, side * rng_.Uniform(14, 24), spec.width_m, static_cast<float>(rng_.Uniform(5, 8)),
                  spec.height_m, spec, rng_.Chance(0.6), side);
    }
    // A low stone wall along part of the path.
    if (rng_.Chance(0.6)) {
      const double w0 = a + rng_.Uniform(0, (b - a) * 0.5);
      Fence(w0, std::min(b, w0 + rng_.Uniform(15, 40)), side * (kRoadHalfWidth + 2.3f), 0.7f, p_.walls[1]);
    }
  }

  void StreetTrees(double a, double b, float side, double p) {
    for (double s = a + rng_.Uniform(3, 12); s < b; s += rng_.Uniform(14, 26)) {
      if (rng_.Chance(p)) Tree(s, side * (kRoadHalfWidth + 1.2), 0.8);
    }
  }

  void Tree(double s, double lateral, double scale) {
    const Eigen::Vector2d base2 = w_.route.Offset(s, lateral);
    const float trunk_h = static_cast<float>(rng_.Uniform(2.2, 3.6) * scale);
    const float tw = static_cast<float>(0.16 * scale + rng_.Uniform(0, 0.06));
    const int bark[6] = {p_.bark, p_.bark, p_.bark, p_.bark, -1, -1};
    SceneObject trunk;
    trunk.mesh.AddBox(Lift(base2, kKerbHeight), static_cast<float>(rng_.Uniform(0, 3.14)), tw, tw, trunk_h + 0.8f, bark);
    // Bare branches: visible in winter, hidden inside the crown otherwise.
    const V3 top = Lift(base2, kKerbHeight + trunk_h);
    const int nb = rng_.Int(5, 8);
    for (int k = 0; k < nb; ++k) {
      const float yaw = static_cast<float>(2 * M_PI * k / nb + rng_.Uniform(-0.3, 0.3));
      const float up = static_cast<float>(rng_.Uniform(0.5, 1.0));
      const float len = static_cast<float>(rng_.Uniform(1.4, 2.6) * scale);
      const V3 dir = V3(std::cos(yaw) * std::cos(up), std::sin(yaw) * std::cos(up), std::sin(up));
      Mesh branch;
      const int bf[6] = {p_.bark, p_.bark, p_.bark, p_.bark, p_.bark, -1};
      branch.AddBox(V3(0, 0, 0), 0, 0.06f * static_cast<float>(scale), 0.06f * static_cast<float>(scale), len, bf);
      // Rotate the vertical box onto `dir`.
      const Eigen::Quaternionf q = Eigen::Quaternionf::FromTwoVectors(V3::UnitZ(), dir);
      Eigen::Affine3f tf = Eigen::Translation3f(top + V3(0, 0, static_cast<float>(rng_.Uniform(0, 0.8)))) * q;
      trunk.mesh.Append(branch, tf);
    }
    w_.scene.objects.push_back(std::move(trunk));
    SceneObject crown;
    crown.role = ObjectRole::kCrown;
    crown.variant = static_cast<float>(rng_.Unit());
    const float r = static_cast<float>(rng_.Uniform(1.8, 3.0) * scale);
    const V3 radii(r * static_cast<float>(rng_.Uniform(0.85, 1.15)), r * static_cast<float>(rng_.Uniform(0.85, 1.15)),
                   r * static_cast<float>(rng_.Uniform(1.0, 1.35)));
    crown.mesh.AddEllipsoid(top + V3(0, 0, radii.z() * 0.75f), radii, 2, p_.leaves,
                            static_cast<float>(rng_.Uniform(0, 6.28)));
    w_.scene.objects.push_back(std::move(crown));
  }

  void Bush(double s, double lateral) {
    SceneObject bush;
    const float r = static_cast<float>(rng_.Uniform(0.6, 1.3));
    bush.mesh.AddEllipsoid(Lift(w_.route.Offset(s, lateral), kKerbHeight + r * 0.5f),
                           V3(r * 1.3f, r, r * 0.8f), 1, p_.hedge, static_cast<float>(rng_.Uniform(0, 6.28)));
    w_.scene.objects.push_back(std::move(bush));
  }

  // A run of boxes following the route, `height` tall.
  void Fence(double a, double b, double lateral, float height, int material = -1) {
    if (material < 0) material = p_.fence;
    SceneObject obj;
    const int faces[6] = {material, material, material, material, material, -1};
    for (double s = a; s < b; s += 4.0) {
      const double e = std::min(b, s + 4.0);
      const double mid = 0.5 * (s + e);
      obj.mesh.AddBox(Lift(w_.route.Offset(mid, lateral), kKerbHeight), static_cast<float>(w_.route.Heading(mid)),
                      static_cast<float>(e - s) / 2, 0.05f, height, faces);
    }
    w_.scene.objects.push_back(std::move(obj));
  }

  void Hedge(double a, double b, double lateral, float height) {
    SceneObject obj;
    const int faces[6] = {p_.hedge, p_.hedge, p_.hedge, p_.hedge, p_.hedge, -1};
    for (double s = a; s < b; s += 3.0) {
      const double e = std::min(b, s + 3.0);
      const double mid = 0.5 * (s + e);
      obj.mesh.AddBox(Lift(w_.route.Offset(mid, lateral), kKerbHeight), static_cast<float>(w_.route.Heading(mid)),
                      static_cast<float>(e - s) / 2 + 0.05f, 0.45f, height * static_cast<float>(rng_.Uniform(0.9, 1.1)),
                      faces);
    }
    w_.scene.objects.push_back(std::move(obj));
  }

  // Lamp posts, signs, bins and benches on the sidewalk.
  void Furniture(double a, double b, float side, Area area) {
    const float walk_lateral = side * (kRoadHalfWidth + 0.6f);
    for (double c0 = a; c0 < b; c0 += kChunk) {
      SceneObject obj;
      const double c1 = std::min(b, c0 + kChunk);
      for (double s = c0 + rng_.Uniform(0, 6); s < c1; s += rng_.Uniform(8, 16)) {
        const V3 base = Lift(w_.route.Offset(s, walk_lateral), kKerbHeight);
        const float yaw = static_cast<float>(w_.route.Heading(s));
        const double kind = rng_.Unit();
        const int pole[6] = {p_.dark_metal, p_.dark_metal, p_.dark_metal, p_.dark_metal, p_.dark_metal, -1};
        if (kind < 0.35) {  // lamp post with an arm
          obj.mesh.AddBox(base, yaw, 0.08f, 0.08f, 6.0f, pole);
          const V3 arm = base + V3(0, 0, 5.8f) - Lift(w_.route.Left(s), 0) * (side * 0.9f);
          obj.mesh.AddBox(arm, yaw + 1.5708f, 0.9f, 0.06f, 0.12f, pole);
          const int lamp[6] = {p_.metal, p_.metal, p_.metal, p_.metal, p_.metal, p_.metal};
          obj.mesh.AddBox(arm - Lift(w_.route.Left(s), 0) * (side * 0.7f) - V3(0, 0, 0.2f), yaw, 0.3f, 0.18f, 0.2f, lamp);
        } else if (kind < 0.7) {  // a sign on a pole, facing the traffic
          obj.mesh.AddBox(base, yaw, 0.04f, 0.04f, 2.6f, pole);
          const int sign = p_.signs[rng_.Int(0, static_cast<int>(p_.signs.size()) - 1)];
          const float sw = static_cast<float>(rng_.Uniform(0.5, 1.0)), sh = static_cast<float>(rng_.Uniform(0.4, 0.8));
          const int sf[6] = {sign, sign, pole[0], pole[0], pole[0], pole[0]};
          obj.mesh.AddBox(base + V3(0, 0, 2.0f), yaw + static_cast<float>(rng_.Uniform(-0.3, 0.3)) + (area == Area::kPark ? 1.57f : 0.0f),
                          0.02f, sw / 2, sh, sf);
        } else if (kind < 0.85) {  // bin
          const int bin[6] = {p_.metal, p_.metal, p_.metal, p_.metal, p_.dark_metal, -1};
          obj.mesh.AddBox(base + Lift(w_.route.Left(s), 0) * (side * 1.2f), yaw, 0.3f, 0.3f, 0.95f, bin);
        } else {  // bench, facing the road
          const V3 at = base + Lift(w_.route.Left(s), 0) * (side * 1.6f);
          const int wood[6] = {p_.fence, p_.fence, p_.fence, p_.fence, p_.fence, -1};
          obj.mesh.AddBox(at, yaw, 0.9f, 0.25f, 0.45f, wood);
          obj.mesh.AddBox(at + Lift(w_.route.Left(s), 0) * (side * 0.25f), yaw, 0.9f, 0.04f, 0.9f, wood);
        }
      }
      if (!obj.mesh.triangles.empty()) w_.scene.objects.push_back(std::move(obj));
    }
  }

  void PaintFacades() {
    ParallelFor(facades_.size(), threads_, [&](std::size_t i) {
      w_.scene.textures[facades_[i].first] = Texture(PaintFacade(facades_[i].second, density_));
    });
  }

  World& w_;
  std::uint64_t seed_;
  float density_;
  int threads_;
  Rng rng_;
  Palette p_{};
  std::vector<std::pair<int, FacadeSpec>> facades_;
};

}  // namespace

Eigen::AlignedBox3f World::SectionBounds(const Section& section, float margin) const {
  Eigen::AlignedBox3f box;
  for (double s = section.s0 - margin; s <= section.s1 + margin; s += 2.0) {
    for (float lateral : {-kGroundExtent, kGroundExtent}) {
      box.extend(Lift(route.Offset(std::clamp(s, 0.0, route.length()), lateral), 0));
    }
  }
  box.extend(V3(box.min().x(), box.min().y(), -0.5f));
  box.extend(V3(box.max().x(), box.max().y(), 30.0f));
  return box;
}

World BuildWorld(std::vector<Section> sections, std::uint64_t seed, float density, int threads) {
  World world;
  world.sections = std::move(sections);
  WorldBuilder(&world, seed, density, threads).Build();
  return world;
}

}  // namespace proca::synth
