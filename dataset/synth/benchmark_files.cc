#include <algorithm>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/input_error.h"
#include "core/parallel_for.h"
#include "core/random.h"
#include "core/text_io.h"
#include "dataset/camera_list_io.h"
#include "dataset/pose_list_io.h"
#include "dataset/synth/benchmark_plan.h"
#include "dataset/synth/image_files.h"
#include "dataset/synth/render.h"
#include "dataset/synth/scene_export.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace proca::synth {
namespace {

std::string RelativeName(const Job& job, const Context& ctx) {
  const char* sub = job.role == Job::kDatabase ? "database" : "query";
  return "slice" + std::to_string(ctx.section->slice) + "/" + sub + "/" + job.name;
}

}  // namespace

void WriteBenchmarkFiles(const SynthOptions& options, const Preset& preset, const World& world, const CameraRig& rig,
                         const std::vector<Section>& slices, const std::vector<Context>& contexts,
                         const std::vector<Job>& jobs, SynthSummary* summary) {
  WriteCameraList(options.out / "intrinsics.txt", {{"c0", rig.cameras[0]}, {"c1", rig.cameras[1]}},
                  "proca synthetic benchmark: CMU-Seasons PINHOLE c0/c1 scaled to " + std::to_string(preset.width) +
                      "x" + std::to_string(preset.height) + "\nCAMERA_ID MODEL WIDTH HEIGHT fx fy cx cy");
  const LocalEnuFrame enu(kOrigin);
  Rng gps_rng(options.seed, 99);
  std::ostringstream gps, gps_true;
  const std::string gps_header = "# image latitude longitude altitude (WGS84), ENU origin " +
                                 FormatDouble(kOrigin.latitude_deg) + " " + FormatDouble(kOrigin.longitude_deg) +
                                 " " + FormatDouble(kOrigin.altitude_m) + "\n";
  gps << gps_header << "# noise sigma " << FormatDouble(options.gps_noise_m) << " m per axis\n";
  gps_true << gps_header << "# noiseless\n";
  json images = json::object();
  json training = json::object();
  for (const Condition& c : AllConditions()) {
    for (const char* suffix : {"", "O"}) training[std::string("CMU_urban/train") + c.domain + suffix] = json::array();
  }
  std::map<int, std::vector<NamedPose>> db_poses;
  std::vector<NamedPose> train_poses;
  std::map<int, std::vector<std::string>> test_names;
  std::map<std::pair<int, std::string>, std::vector<NamedPose>> query_poses;
  for (const Job& job : jobs) {
    const Context& ctx = contexts[job.context];
    const bool occluded = job.occlusion > options.occluded_share;
    if (job.role == Job::kTrain) {
      training[std::string("CMU_urban/train") + ctx.condition->domain + (occluded ? "O" : "")].push_back(job.name);
      train_poses.push_back({job.name, job.pose});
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
    images[rel] = {{"role", RoleName(ctx.role)},
                   {"condition", ctx.condition->Label()},
                   {"weather", ctx.condition->weather},
                   {"foliage", FoliageName(ctx.condition->foliage)},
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
    if (options.gps_noise_m > 0) {
      for (int k = 0; k < 3; ++k) noise[k] = gps_rng.Normal() * options.gps_noise_m;  // in a fixed order
    }
    const Eigen::Vector3d noisy_enu = c + noise;
    const GeodeticPoint noisy = enu.ToGeodetic(noisy_enu);
    gps << rel << ' ' << FormatDouble(noisy.latitude_deg) << ' ' << FormatDouble(noisy.longitude_deg) << ' '
        << FormatDouble(noisy.altitude_m) << '\n';
    gps_true << rel << ' ' << FormatDouble(truth.latitude_deg) << ' ' << FormatDouble(truth.longitude_deg) << ' '
             << FormatDouble(truth.altitude_m) << '\n';
  }
  for (const Section& sec : slices) {
    const fs::path dir = SliceDir(options.out, sec.slice);
    fs::create_directories(dir / "camera-poses");
    WriteCmuPoses(dir / ("ground-truth-database-images-slice" + std::to_string(sec.slice) + ".txt"), db_poses[sec.slice]);
    std::string list;
    for (const std::string& n : test_names[sec.slice]) list += n + "\n";
    WriteFileAtomically(dir / ("test-images-slice" + std::to_string(sec.slice) + ".txt"), list);
    summary->slices.push_back(sec.slice);
  }
  for (const auto& [key, poses] : query_poses) {
    WriteCmuPoses(SliceDir(options.out, key.first) / "camera-poses" / ("query-" + key.second + ".txt"), poses);
  }
  for (const auto& [folder, names] : training.items()) {
    if (names.empty()) {
      throw InputError("training folder " + folder + " came out empty: raise --train-frames");
    }
  }
  WriteFileAtomically(options.out / "training" / "CMU_Seasons_Occlusions.json", training.dump(1) + "\n");
  // Where each training image was taken, so that place codes can be
  // supervised by position (proca train reads it when present).
  WriteCmuPoses(options.out / "training" / kTrainingPosesFile, train_poses);
  WriteFileAtomically(options.out / "gps.txt", gps.str());
  if (options.gps_noise_m > 0) WriteFileAtomically(options.out / "gps-noiseless.txt", gps_true.str());
  json conditions = {
      {"origin",
       {{"latitude", kOrigin.latitude_deg}, {"longitude", kOrigin.longitude_deg}, {"altitude", kOrigin.altitude_m}}},
      {"occluded_share", options.occluded_share},
      {"conditions", json::array()},
      {"images", images}};
  for (const Condition& c : AllConditions()) {
    conditions["conditions"].push_back({{"domain", std::string(1, c.domain)}, {"date", c.date},
                                        {"condition", c.Label()}, {"reference", c.IsReference()}});
  }
  WriteFileAtomically(options.out / "conditions.json", conditions.dump(1) + "\n");
  WriteStaticScenePly(options.out / "scene.ply", world.scene);
}

void WriteContactSheetFor(const SynthOptions& options, const Preset& preset, const World& world, const CameraRig& rig,
                          const std::vector<Section>& slices, const std::map<char, Drive>& drives,
                          const std::vector<Job>& jobs) {
  const Section& sec = slices.front();
  const double s = 0.5 * (sec.s0 + sec.s1);
  const Pose pose = rig.rig_to_camera[0] * drives.at('A').RigPose(world.route, s);
  std::vector<Thumbnail> cells(AllConditions().size());
  ParallelFor(cells.size(), options.threads, [&](std::size_t i) {
    const Condition& c = AllConditions()[i];
    const Drive& drive = drives.at(c.domain);
    RenderContext rc;
    BuildContext(world, {&c, &drive, &sec, Job::kQuery}, preset.shadow_resolution_m, options.seed, true, &rc);
    const std::vector<SceneObject> moving =
        MovingAt(world, rc.traffic, (s - sec.s0) / drive.speed_mps, s, 80);
    std::vector<const SceneObject*> draw = rc.draw;
    for (const SceneObject& m : moving) draw.push_back(&m);
    VisibilityBuffer vis;
    RenderedImage img;
    RenderImage(world.scene, drive.look, rc.shadows, draw, RenderCamera::FromPose(pose, rig.cameras[0]),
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
  WriteContactSheet(options.out / "contact-sheet.png", cells, 4, 256, 192,
                    "proca synth: slice " + std::to_string(sec.slice) +
                        ", one place under the 12 CMU-Seasons conditions; most occluded queries");
}

}  // namespace proca::synth
