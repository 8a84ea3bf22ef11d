#include "dataset/synth/benchmark_plan.h"

#include <cstdio>

#include "core/input_error.h"
#include "core/random.h"
#include "dataset/synth/render.h"

namespace proca::synth {

Preset GetPreset(const std::string& name) {
  const std::vector<char> all_queries = {'B', 'C', 'D', 'E', 'F', 'G', 'H', 'I', 'J', 'K', 'L'};
  if (name == "tiny") {
    return {256, 192, {{Area::kUrban, 3, 30}, {Area::kPark, 20, 30}}, 40, 30, 3.0, 6,
            {'B', 'F', 'J'}, 0.15f};
  }
  if (name == "small") {
    return {512, 384,
            {{Area::kUrban, 4, 118}, {Area::kSuburban, 10, 118}, {Area::kPark, 20, 118}},
            124, 118, 6.0, 62, all_queries, 0.1f};
  }
  if (name == "full") {
    Preset p{1024, 768, {}, 400, 300, 3.0, 400, all_queries, 0.08f};
    for (int s = 2; s <= 25; ++s) p.slices.push_back({AreaOfSlice(s), s, 300});
    return p;
  }
  std::string known;
  for (const std::string& n : proca::SynthPresetNames()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("unknown preset '" + name + "' (known: " + known + ")");
}

const char* RoleName(Job::Role role) {
  switch (role) {
    case Job::kDatabase: return "database";
    case Job::kQuery: return "query";
    case Job::kTrain: return "train";
  }
  return "?";
}

void BuildContext(const World& world, const Context& ctx, float shadow_res, std::uint64_t seed,
                  bool with_traffic, RenderContext* rc) {
  if (with_traffic) {
    rc->traffic = MakeTraffic(world, *ctx.section, *ctx.drive, ctx.condition->IsReference(),
                                     seed ^ ctx.drive->seed);
  }
  rc->draw.clear();
  for (const SceneObject& o : world.scene.objects) {
    if (o.role == ObjectRole::kCrown && !CrownInLeaf(ctx.condition->foliage, o.variant)) continue;
    rc->draw.push_back(&o);
  }
  for (const SceneObject& o : rc->traffic.parked) rc->draw.push_back(&o);
  if (ctx.drive->look.shadows) {
    const Eigen::AlignedBox3f region = world.SectionBounds(*ctx.section, 35);
    Eigen::AlignedBox3f casters_box = region;
    casters_box.extend(region.min() - Eigen::Vector3f(40, 40, 0));
    casters_box.extend(region.max() + Eigen::Vector3f(40, 40, 0));
    std::vector<const SceneObject*> casters;
    for (const SceneObject* o : rc->draw) {
      if (casters_box.intersects(o->bounds)) casters.push_back(o);
    }
    rc->shadows = ShadowMap(ctx.drive->look.towards_sun, region, shadow_res, casters);
  } else {
    rc->shadows = ShadowMap();
  }
}

std::vector<SceneObject> ForcedOccluders(const World& world, double s, std::uint64_t seed) {
  Rng rng(seed, static_cast<std::uint64_t>(s * 1000));
  std::vector<SceneObject> out;
  for (float side : {1.0f, -1.0f}) {
    const double ahead = s + rng.Uniform(4.5, 9.0);
    const bool person = rng.Chance(0.3);
    const double lateral = person ? side * (kRoadHalfWidth + rng.Uniform(0.6, 2.0))
                                  : side * (kRoadHalfWidth - kParkingWidth / 2);
    const Eigen::Vector2d p = world.route.Offset(ahead, lateral);
    const float yaw = static_cast<float>(world.route.Heading(ahead) + (side > 0 ? M_PI : 0.0));
    const OccluderKind kind = person ? OccluderKind::kPedestrian
                                            : (rng.Chance(0.7) ? OccluderKind::kCar : OccluderKind::kVan);
    out.push_back(MakeOccluder(world, kind, rng.Int(0, 9),
                                      Eigen::Vector3f(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                                      person ? kKerbHeight : 0.0f),
                                      yaw));
    out.back().casts_shadow = false;
  }
  return out;
}

std::filesystem::path SliceDir(const std::filesystem::path& out, int slice) { return out / ("slice" + std::to_string(slice)); }

std::string ImageName(int index, int camera, long long timestamp_us) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "img_%05d_c%d_%lldus.jpg", index, camera, timestamp_us);
  return buf;
}

std::string MaskName(const std::string& image) {
  return image.substr(0, image.size() - 4) + ".png";
}

}  // namespace proca::synth
