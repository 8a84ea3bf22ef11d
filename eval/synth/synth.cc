#include "eval/synth/synth.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "eval/camera_list_io.h"
#include "eval/pose_list_io.h"
#include "eval/synth/conditions.h"
#include "eval/synth/image_files.h"
#include "eval/synth/parallel.h"
#include "eval/synth/random.h"
#include "eval/synth/render.h"
#include "eval/synth/scene_export.h"
#include "eval/synth/traversal.h"
#include "eval/synth/world.h"
#include "eval/text_io.h"
#include "geometry/geodetic.h"
#include "geometry/input_error.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace proca {
namespace {

using synth::Condition;
using synth::Rng;
using synth::Drive;
using synth::Section;

constexpr const char* kManifestName = "synth-manifest.json";
constexpr const char* kFormatVersion = "proca-synth-1";
// The ENU origin of the world: Pittsburgh, where CMU-Seasons was recorded.
const GeodeticPoint kOrigin{40.4406, -79.9959, 230.0};

struct Preset {
  int width, height;
  std::vector<Section> slices;
  double train_length_m;
  int reference_frames;     // per camera and slice
  double query_spacing_m;
  int train_frames;         // per domain and camera
  std::vector<char> query_domains;
  float shadow_resolution_m;
};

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
  for (const std::string& n : SynthPresetNames()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("unknown preset '" + name + "' (known: " + known + ")");
}

// One image to render.
struct Job {
  enum Role { kDatabase, kQuery, kTrain } role;
  std::size_t context;  // index into contexts
  double s;
  int camera;
  int frame_index;
  bool forced_occluder;  // training frames that get traffic of their own
  std::string name;
  Pose pose;            // world to camera
  double occlusion = 0;
  fs::path image, mask;  // final paths (training: set after rendering)
};

// One drive over one section: its traffic, shadows and draw list.
struct Context {
  const Condition* condition;
  const Drive* drive;
  const Section* section;
  std::string role;  // database, query, train
};

fs::path SliceDir(const fs::path& out, int slice) { return out / ("slice" + std::to_string(slice)); }

std::string ImageName(int index, int camera, long long timestamp_us) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "img_%05d_c%d_%lldus.jpg", index, camera, timestamp_us);
  return buf;
}

std::string MaskName(const std::string& image) {
  return image.substr(0, image.size() - 4) + ".png";
}

json CanonicalOptions(const SynthOptions& o, const Preset& p) {
  return {{"format", kFormatVersion},     {"preset", o.preset},
          {"seed", o.seed},               {"width", p.width},
          {"height", p.height},           {"reference_frames", p.reference_frames},
          {"query_spacing_m", p.query_spacing_m}, {"train_frames", p.train_frames},
          {"gps_noise_m", o.gps_noise_m}, {"occluded_share", o.occluded_share}};
}

bool IsEmptyDir(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir, ec) && fs::directory_iterator(dir) == fs::directory_iterator();
}

// Decides whether to start afresh, resume or refuse; returns true to resume.
bool PrepareOutput(const SynthOptions& o, const json& options) {
  std::error_code ec;
  const fs::path manifest = o.out / kManifestName;
  if (fs::exists(o.out, ec) && !fs::is_directory(o.out, ec)) {
    throw InputError::InFile(o.out.string(), "exists and is not a folder");
  }
  if (fs::exists(o.out, ec) && !IsEmptyDir(o.out)) {
    bool same = false, complete = false;
    if (fs::is_regular_file(manifest, ec)) {
      std::ifstream in(manifest);
      const json m = json::parse(in, nullptr, /*allow_exceptions=*/false);
      same = m.is_object() && m.value("options", json()) == options;
      complete = m.is_object() && m.value("complete", false);
    }
    if (o.force) {
      for (const fs::directory_entry& e : fs::directory_iterator(o.out)) fs::remove_all(e.path());
      return false;
    }
    if (same && !complete) return true;
    throw InputError::InFile(o.out.string(), same ? "already holds this benchmark (use --force to render it again)"
                                                  : "is not empty (use --force to replace its contents)");
  }
  fs::create_directories(o.out, ec);
  if (ec) throw InputError::InFile(o.out.string(), "cannot create folder: " + ec.message());
  return false;
}

void WriteManifest(const fs::path& out, const json& options, bool complete, const json& summary = {}) {
  json m = {{"options", options}, {"complete", complete}};
  if (!summary.is_null()) m["summary"] = summary;
  WriteFileAtomically(out / kManifestName, m.dump(2) + "\n");
}

// Everything one drive over one section needs: traffic, shadows, draw list.
struct RenderContext {
  synth::Traffic traffic;
  synth::ShadowMap shadows;
  std::vector<const synth::SceneObject*> draw;  // static world + crowns in leaf + parked
};

void BuildContext(const synth::World& world, const Context& ctx, float shadow_res, std::uint64_t seed,
                  bool with_traffic, RenderContext* rc) {
  if (with_traffic) {
    rc->traffic = synth::MakeTraffic(world, *ctx.section, *ctx.drive, ctx.condition->IsReference(),
                                     seed ^ ctx.drive->seed);
  }
  rc->draw.clear();
  for (const synth::SceneObject& o : world.scene.objects) {
    if (o.role == synth::ObjectRole::kCrown && !synth::CrownInLeaf(ctx.condition->foliage, o.variant)) continue;
    rc->draw.push_back(&o);
  }
  for (const synth::SceneObject& o : rc->traffic.parked) rc->draw.push_back(&o);
  if (ctx.drive->look.shadows) {
    const Eigen::AlignedBox3f region = world.SectionBounds(*ctx.section, 35);
    Eigen::AlignedBox3f casters_box = region;
    casters_box.extend(region.min() - Eigen::Vector3f(40, 40, 0));
    casters_box.extend(region.max() + Eigen::Vector3f(40, 40, 0));
    std::vector<const synth::SceneObject*> casters;
    for (const synth::SceneObject* o : rc->draw) {
      if (casters_box.intersects(o->bounds)) casters.push_back(o);
    }
    rc->shadows = synth::ShadowMap(ctx.drive->look.towards_sun, region, shadow_res, casters);
  } else {
    rc->shadows = synth::ShadowMap();
  }
}

// Frame-local traffic for the training split: a vehicle or pedestrian in
// each camera's view, so every domain has occluded and clear images.
std::vector<synth::SceneObject> ForcedOccluders(const synth::World& world, double s, std::uint64_t seed) {
  Rng rng(seed, static_cast<std::uint64_t>(s * 1000));
  std::vector<synth::SceneObject> out;
  for (float side : {1.0f, -1.0f}) {
    const double ahead = s + rng.Uniform(4.5, 9.0);
    const bool person = rng.Chance(0.3);
    const double lateral = person ? side * (synth::kRoadHalfWidth + rng.Uniform(0.6, 2.0))
                                  : side * (synth::kRoadHalfWidth - synth::kParkingWidth / 2);
    const Eigen::Vector2d p = world.route.Offset(ahead, lateral);
    const float yaw = static_cast<float>(world.route.Heading(ahead) + (side > 0 ? M_PI : 0.0));
    const synth::OccluderKind kind = person ? synth::OccluderKind::kPedestrian
                                            : (rng.Chance(0.7) ? synth::OccluderKind::kCar : synth::OccluderKind::kVan);
    out.push_back(synth::MakeOccluder(world, kind, rng.Int(0, 9),
                                      Eigen::Vector3f(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                                      person ? synth::kKerbHeight : 0.0f),
                                      yaw));
    out.back().casts_shadow = false;
  }
  return out;
}

}  // namespace

namespace {

std::string RelativeName(const Job& job, const Context& ctx) {
  const char* sub = job.role == Job::kDatabase ? "database" : "query";
  return "slice" + std::to_string(ctx.section->slice) + "/" + sub + "/" + job.name;
}

void WriteBenchmarkFiles(const SynthOptions& o, const Preset& preset, const synth::World& world,
                         const synth::CameraRig& rig, const std::vector<Section>& slices,
                         const std::vector<Context>& contexts, const std::vector<Job>& jobs,
                         SynthSummary* summary) {
  WriteCameraList(o.out / "intrinsics.txt", {{"c0", rig.cameras[0]}, {"c1", rig.cameras[1]}},
                  "proca synthetic benchmark: CMU-Seasons PINHOLE c0/c1 scaled to " +
                      std::to_string(preset.width) + "x" + std::to_string(preset.height) +
                      "\nCAMERA_ID MODEL WIDTH HEIGHT fx fy cx cy");
  const LocalEnuFrame enu(kOrigin);
  Rng gps_rng(o.seed, 99);
  std::ostringstream gps, gps_true;
  const std::string gps_header = "# image latitude longitude altitude (WGS84), ENU origin " +
                                 FormatDouble(kOrigin.latitude_deg) + " " + FormatDouble(kOrigin.longitude_deg) +
                                 " " + FormatDouble(kOrigin.altitude_m) + "\n";
  gps << gps_header << "# noise sigma " << FormatDouble(o.gps_noise_m) << " m per axis\n";
  gps_true << gps_header << "# noiseless\n";
  json images = json::object();
  json training = json::object();
  for (const Condition& c : synth::AllConditions()) {
    for (const char* suffix : {"", "O"}) training[std::string("CMU_urban/train") + c.domain + suffix] = json::array();
  }
  std::map<int, std::vector<NamedPose>> db_poses;
  std::map<int, std::vector<std::string>> test_names;
  std::map<std::pair<int, std::string>, std::vector<NamedPose>> query_poses;
  for (const Job& job : jobs) {
    const Context& ctx = contexts[job.context];
    const bool occluded = job.occlusion > o.occluded_share;
    if (job.role == Job::kTrain) {
      training[std::string("CMU_urban/train") + ctx.condition->domain + (occluded ? "O" : "")].push_back(job.name);
      ++summary->training_images;
      continue;
    }
    const int slice = ctx.section->slice;
    if (job.role == Job::kDatabase) {
      db_poses[slice].push_back({job.name, job.pose});
      ++summary->reference_images;
    } else {
      test_names[slice].push_back(job.name);
      query_poses[{slice, ctx.condition->date}].push_back({job.name, job.pose});
      ++summary->query_images;
      summary->occluded_queries += occluded;
    }
    const std::string rel = RelativeName(job, ctx);
    images[rel] = {{"role", ctx.role},
                   {"condition", ctx.condition->Label()},
                   {"weather", ctx.condition->weather},
                   {"foliage", synth::FoliageName(ctx.condition->foliage)},
                   {"snow", ctx.condition->snow},
                   {"date", ctx.condition->date},
                   {"domain", std::string(1, ctx.condition->domain)},
                   {"area", std::string(AreaName(ctx.section->area))},
                   {"slice", slice},
                   {"camera", "c" + std::to_string(job.camera)},
                   {"occlusion", job.occlusion},
                   {"occluded", occluded}};
    const Eigen::Vector3d c = job.pose.Center();
    const GeodeticPoint truth = enu.ToGeodetic(c);
    Eigen::Vector3d noise = Eigen::Vector3d::Zero();
    if (o.gps_noise_m > 0) {
      for (int k = 0; k < 3; ++k) noise[k] = gps_rng.Normal() * o.gps_noise_m;  // in a fixed order
    }
    const Eigen::Vector3d noisy_enu = c + noise;
    const GeodeticPoint noisy = enu.ToGeodetic(noisy_enu);
    gps << rel << ' ' << FormatDouble(noisy.latitude_deg) << ' ' << FormatDouble(noisy.longitude_deg) << ' '
        << FormatDouble(noisy.altitude_m) << '\n';
    gps_true << rel << ' ' << FormatDouble(truth.latitude_deg) << ' ' << FormatDouble(truth.longitude_deg) << ' '
             << FormatDouble(truth.altitude_m) << '\n';
  }
  for (const Section& sec : slices) {
    const fs::path dir = SliceDir(o.out, sec.slice);
    fs::create_directories(dir / "camera-poses");
    WriteCmuPoses(dir / ("ground-truth-database-images-slice" + std::to_string(sec.slice) + ".txt"), db_poses[sec.slice]);
    std::string list;
    for (const std::string& n : test_names[sec.slice]) list += n + "\n";
    WriteFileAtomically(dir / ("test-images-slice" + std::to_string(sec.slice) + ".txt"), list);
    summary->slices.push_back(sec.slice);
  }
  for (const auto& [key, poses] : query_poses) {
    WriteCmuPoses(SliceDir(o.out, key.first) / "camera-poses" / ("query-" + key.second + ".txt"), poses);
  }
  for (const auto& [folder, names] : training.items()) {
    if (names.empty()) {
      throw InputError("training folder " + folder + " came out empty: raise --train-frames");
    }
  }
  WriteFileAtomically(o.out / "training" / "CMU_Seasons_Occlusions.json", training.dump(1) + "\n");
  WriteFileAtomically(o.out / "gps.txt", gps.str());
  if (o.gps_noise_m > 0) WriteFileAtomically(o.out / "gps-noiseless.txt", gps_true.str());
  json conditions = {{"origin", {{"latitude", kOrigin.latitude_deg}, {"longitude", kOrigin.longitude_deg},
                                 {"altitude", kOrigin.altitude_m}}},
                     {"occluded_share", o.occluded_share},
                     {"conditions", json::array()},
                     {"images", images}};
  for (const Condition& c : synth::AllConditions()) {
    conditions["conditions"].push_back({{"domain", std::string(1, c.domain)}, {"date", c.date},
                                        {"condition", c.Label()}, {"reference", c.IsReference()}});
  }
  WriteFileAtomically(o.out / "conditions.json", conditions.dump(1) + "\n");
  synth::WriteStaticScenePly(o.out / "scene.ply", world.scene);
}

void WriteContactSheetFor(const SynthOptions& o, const Preset& preset, const synth::World& world,
                          const synth::CameraRig& rig, const std::vector<Section>& slices,
                          const std::map<char, Drive>& drives, const std::vector<Job>& jobs) {
  const Section& sec = slices.front();
  const double s = 0.5 * (sec.s0 + sec.s1);
  const Pose pose = rig.rig_to_camera[0] * drives.at('A').RigPose(world.route, s);
  std::vector<synth::Thumbnail> cells(synth::AllConditions().size());
  synth::ParallelFor(cells.size(), o.threads, [&](std::size_t i) {
    const Condition& c = synth::AllConditions()[i];
    const Drive& drive = drives.at(c.domain);
    RenderContext rc;
    BuildContext(world, {&c, &drive, &sec, "query"}, preset.shadow_resolution_m, o.seed, true, &rc);
    const std::vector<synth::SceneObject> moving =
        synth::MovingAt(world, rc.traffic, (s - sec.s0) / drive.speed_mps, s, 80);
    std::vector<const synth::SceneObject*> draw = rc.draw;
    for (const synth::SceneObject& m : moving) draw.push_back(&m);
    synth::VisibilityBuffer vis;
    synth::RenderedImage img;
    synth::RenderImage(world.scene, drive.look, rc.shadows, draw, synth::RenderCamera::FromPose(pose, rig.cameras[0]),
                       static_cast<std::uint32_t>(drive.seed), &vis, &img);
    cells[i].label = std::string(1, c.domain) + " " + c.date + " " + c.Label();
    cells[i].rgb = std::move(img.rgb);
    cells[i].width = img.width;
    cells[i].height = img.height;
  });
  // The most occluded queries, with their masks tinted red.
  std::vector<const Job*> queries;
  for (const Job& j : jobs) {
    if (j.role == Job::kQuery) queries.push_back(&j);
  }
  std::sort(queries.begin(), queries.end(), [](const Job* a, const Job* b) {
    return a->occlusion != b->occlusion ? a->occlusion > b->occlusion : a->name < b->name;
  });
  for (std::size_t k = 0; k < std::min<std::size_t>(4, queries.size()); ++k) {
    char label[160];
    std::snprintf(label, sizeof(label), "occluded %.1f%% %s", 100 * queries[k]->occlusion,
                  queries[k]->name.substr(0, 18).c_str());
    cells.push_back({label, queries[k]->image, {}, 0, 0, queries[k]->mask});
  }
  synth::WriteContactSheet(o.out / "contact-sheet.png", cells, 4, 256, 192,
                           "proca synth: slice " + std::to_string(sec.slice) +
                               ", one place under the 12 CMU-Seasons conditions; most occluded queries");
}

}  // namespace

std::vector<std::string> SynthPresetNames() { return {"tiny", "small", "full"}; }

SynthSummary RenderSyntheticBenchmark(const SynthOptions& o, const SynthProgress& progress) {
  const auto t_start = std::chrono::steady_clock::now();
  Preset preset = GetPreset(o.preset);
  if (o.out.empty()) throw InputError("an output folder is required (--out)");
  if ((o.width > 0) != (o.height > 0)) throw InputError("give both --width and --height, or neither");
  if (o.width > 0) {
    if (o.width < 64 || o.height < 48 || o.width > 4096 || o.height > 4096) {
      throw InputError("image size must be between 64x48 and 4096x4096");
    }
    preset.width = o.width;
    preset.height = o.height;
  }
  if (o.reference_frames < 0 || o.train_frames < 0 || o.query_spacing_m < 0 || o.gps_noise_m < 0) {
    throw InputError("frame counts, spacing and GPS noise must not be negative");
  }
  if (o.reference_frames > 0) preset.reference_frames = o.reference_frames;
  if (o.query_spacing_m > 0) preset.query_spacing_m = o.query_spacing_m;
  if (o.train_frames > 0) preset.train_frames = o.train_frames;
  if (preset.train_frames < 2) throw InputError("--train-frames must be at least 2 (occluded and clear)");
  if (!(o.occluded_share > 0 && o.occluded_share < 1)) throw InputError("--occluded-share must be in (0, 1)");
  if (o.threads < 1) throw InputError("--threads must be at least 1");

  const json options = CanonicalOptions(o, preset);
  SynthSummary summary;
  summary.resumed = PrepareOutput(o, options);
  WriteManifest(o.out, options, false);

  // The world: the training section first, then the benchmark's slices.
  std::vector<Section> sections;
  sections.push_back({Area::kUrban, 0, preset.train_length_m});
  for (const Section& s : preset.slices) sections.push_back(s);
  const float density = std::clamp(50.0f * preset.width / 512.0f, 16.0f, 100.0f);
  const synth::World world = synth::BuildWorld(sections, o.seed, density, o.threads);
  const Section& train_section = world.sections.front();
  const std::vector<Section> slices(world.sections.begin() + 1, world.sections.end());
  const synth::CameraRig rig = synth::CameraRig::Cmu(preset.width, preset.height);

  // One drive per condition over the slices, and one per domain over the
  // training section (a different day, so different traffic and light).
  const std::vector<Condition>& conditions = synth::AllConditions();
  std::map<char, Drive> drives, train_drives;
  for (const Condition& c : conditions) {
    drives.emplace(c.domain, Drive::Make(c, o.seed, c.IsReference()));
    train_drives.emplace(c.domain, Drive::Make(c, o.seed ^ 0x5eed7a1full, false));
  }

  // Contexts and jobs.
  std::vector<Context> contexts;
  std::vector<Job> jobs;
  std::map<const Drive*, int> frame_counters;
  const auto add_frames = [&](const Context& ctx, Job::Role role, std::vector<double> positions) {
    const std::size_t ci = contexts.size();
    contexts.push_back(ctx);
    int& counter = frame_counters[ctx.drive];
    for (std::size_t k = 0; k < positions.size(); ++k) {
      const double s = positions[k];
      const Pose rig_pose = ctx.drive->RigPose(world.route, s);
      const long long ts = ctx.drive->TimestampUs(s);
      for (int cam = 0; cam < 2; ++cam) {
        Job job{role, ci, s, cam, counter, role == Job::kTrain && k % 2 == 0,
                ImageName(counter, cam, ts), rig.rig_to_camera[cam] * rig_pose, 0, {}, {}};
        if (role != Job::kTrain) {
          const fs::path dir = SliceDir(o.out, ctx.section->slice);
          const char* sub = role == Job::kDatabase ? "database" : "query";
          job.image = dir / sub / job.name;
          job.mask = dir / "masks" / sub / MaskName(job.name);
        }
        jobs.push_back(std::move(job));
      }
      ++counter;
    }
  };
  const Drive& reference = drives.at('A');
  for (const Section& sec : slices) {
    Rng rng(o.seed, 60 + static_cast<std::uint64_t>(sec.slice));
    std::vector<double> ref;
    const double step = (sec.s1 - sec.s0) / preset.reference_frames;
    for (int k = 0; k < preset.reference_frames; ++k) ref.push_back(sec.s0 + (k + 0.5) * step + rng.Uniform(-0.1, 0.1) * step);
    add_frames({&conditions[0], &reference, &sec, "database"}, Job::kDatabase, ref);
  }
  for (char domain : preset.query_domains) {
    const Drive& drive = drives.at(domain);
    for (const Section& sec : slices) {
      Rng rng(o.seed, 70 + static_cast<std::uint64_t>(domain) * 100 + static_cast<std::uint64_t>(sec.slice));
      std::vector<double> q;
      for (double s = sec.s0 + rng.Uniform(0.2, 0.8) * preset.query_spacing_m; s < sec.s1;
           s += preset.query_spacing_m * rng.Uniform(0.9, 1.1)) {
        q.push_back(s);
      }
      add_frames({drive.condition, &drive, &sec, "query"}, Job::kQuery, q);
    }
  }
  for (const Condition& c : conditions) {
    const Drive& drive = train_drives.at(c.domain);
    std::vector<double> t;
    const double step = (train_section.s1 - train_section.s0) / preset.train_frames;
    for (int k = 0; k < preset.train_frames; ++k) t.push_back(train_section.s0 + (k + 0.5) * step);
    add_frames({&c, &drive, &train_section, "train"}, Job::kTrain, t);
  }
  const fs::path train_root = o.out / "training" / "CMU_urban";
  const auto train_dir = [&](const Job& job, bool occluded) {
    return train_root / (std::string("train") + contexts[job.context].condition->domain + (occluded ? "O" : ""));
  };

  // Render, one context at a time (its shadow map is shared by its images).
  std::size_t done = 0;
  const std::size_t total = jobs.size();
  if (progress) progress(0, total);
  for (std::size_t ci = 0; ci < contexts.size(); ++ci) {
    std::vector<std::size_t> mine;
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      if (jobs[j].context == ci) mine.push_back(j);
    }
    // Resume: keep images whose image and mask are both on disk.
    std::vector<std::size_t> todo;
    for (std::size_t j : mine) {
      Job& job = jobs[j];
      bool found = false;
      if (job.role == Job::kTrain) {
        for (bool occ : {false, true}) {
          const fs::path img = train_dir(job, occ) / job.name;
          const fs::path msk = train_root / "masks" / MaskName(job.name);
          if (fs::exists(img) && fs::exists(msk)) {
            job.image = img;
            job.mask = msk;
            found = true;
          }
        }
      } else {
        found = fs::exists(job.image) && fs::exists(job.mask);
      }
      if (found) {
        job.occlusion = synth::ReadMaskShare(job.mask);
        ++done;
      } else {
        todo.push_back(j);
      }
    }
    if (progress) progress(done, total);
    if (todo.empty()) continue;
    const Context& ctx = contexts[ci];
    RenderContext rc;
    BuildContext(world, ctx, preset.shadow_resolution_m, o.seed, ctx.role != "train", &rc);
    std::mutex progress_mutex;
    synth::ParallelFor(todo.size(), o.threads, [&](std::size_t k) {
      Job& job = jobs[todo[k]];
      const double t = (job.s - ctx.section->s0) / ctx.drive->speed_mps;
      std::vector<synth::SceneObject> dynamic =
          ctx.role == "train" ? (job.forced_occluder ? ForcedOccluders(world, job.s, ctx.drive->seed)
                                                     : std::vector<synth::SceneObject>{})
                              : synth::MovingAt(world, rc.traffic, t, job.s, 80);
      std::vector<const synth::SceneObject*> draw = rc.draw;
      for (const synth::SceneObject& d : dynamic) draw.push_back(&d);
      synth::VisibilityBuffer vis;
      synth::RenderedImage img;
      const std::uint32_t sky_seed = static_cast<std::uint32_t>(ctx.drive->seed);
      synth::RenderImage(world.scene, ctx.drive->look, rc.shadows, draw, synth::RenderCamera::FromPose(job.pose, rig.cameras[job.camera]),
                         sky_seed, &vis, &img);
      job.occlusion = img.occlusion;
      if (job.role == Job::kTrain) {
        job.image = train_dir(job, img.occlusion > o.occluded_share) / job.name;
        job.mask = train_root / "masks" / MaskName(job.name);
      }
      fs::create_directories(job.image.parent_path());
      fs::create_directories(job.mask.parent_path());
      // The mask last: an image counts as done only when both exist.
      synth::WriteRgbImage(job.image, img.width, img.height, img.rgb);
      synth::WriteGrayImage(job.mask, img.width, img.height, img.mask);
      std::lock_guard<std::mutex> lock(progress_mutex);
      ++done;
      if (progress) progress(done, total);
    });
  }

  WriteBenchmarkFiles(o, preset, world, rig, slices, contexts, jobs, &summary);
  WriteContactSheetFor(o, preset, world, rig, slices, drives, jobs);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  WriteManifest(o.out, options, true,
                {{"reference_images", summary.reference_images}, {"query_images", summary.query_images},
                 {"training_images", summary.training_images}, {"slices", summary.slices}});
  return summary;
}

}  // namespace proca
