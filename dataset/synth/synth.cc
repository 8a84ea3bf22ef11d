#include "dataset/synth/synth.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/input_error.h"
#include "core/parallel_for.h"
#include "core/random.h"
#include "core/text_io.h"
#include "dataset/synth/benchmark_plan.h"
#include "dataset/synth/image_files.h"
#include "dataset/synth/render.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace proca {
namespace {

using synth::Condition;
using synth::Context;
using synth::Drive;
using synth::Job;
using synth::Preset;
using synth::RenderContext;
using proca::Rng;
using synth::Section;

constexpr const char* kManifestName = "synth-manifest.json";
constexpr const char* kFormatVersion = "proca-synth-1";

json CanonicalOptions(const SynthOptions& options, const Preset& p) {
  json j = {{"format", kFormatVersion},     {"preset", options.preset},
            {"seed", options.seed},         {"width", p.width},
            {"height", p.height},           {"reference_frames", p.reference_frames},
            {"query_spacing_m", p.query_spacing_m}, {"train_frames", p.train_frames},
            {"gps_noise_m", options.gps_noise_m}, {"occluded_share", options.occluded_share}};
  if (!options.slices.empty()) j["slices"] = options.slices;  // absent: all, as before the option
  return j;
}

bool IsEmptyDir(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir, ec) && fs::directory_iterator(dir) == fs::directory_iterator();
}

bool IsSynthOutputEntry(const std::string& name) {
  static const std::set<std::string> kFiles = {kManifestName,  "intrinsics.txt", "conditions.json",
                                               "gps.txt",      "gps-noiseless.txt", "scene.ply",
                                               "contact-sheet.png", "training"};
  if (kFiles.count(name) > 0) return true;
  if (name.rfind("slice", 0) == 0 && name.size() > 5 &&
      name.find_first_not_of("0123456789", 5) == std::string::npos) {
    return true;
  }
  return name.find(".tmp.") != std::string::npos;  // left by an interrupted write
}

// Decides whether to start afresh, resume or refuse; returns true to resume.
bool PrepareOutput(const SynthOptions& options, const json& canonical) {
  std::error_code ec;
  const fs::path manifest = options.out / kManifestName;
  if (fs::exists(options.out, ec) && !fs::is_directory(options.out, ec)) {
    throw InputError::InFile(options.out.string(), "exists and is not a folder");
  }
  if (fs::exists(options.out, ec) && !IsEmptyDir(options.out)) {
    bool same = false, complete = false;
    if (fs::is_regular_file(manifest, ec)) {
      std::ifstream in(manifest);
      const json m = json::parse(in, nullptr, /*allow_exceptions=*/false);
      same = m.is_object() && m.value("options", json()) == canonical;
      complete = m.is_object() && m.value("complete", false);
    }
    if (options.force) {
      // Only ever clear what looks like a benchmark proca wrote, so that a
      // mistyped --out cannot wipe an unrelated folder.
      for (const fs::directory_entry& e : fs::directory_iterator(options.out)) {
        if (!IsSynthOutputEntry(e.path().filename().string())) {
          throw InputError::InFile(options.out.string(), "holds '" + e.path().filename().string() +
                                                       "', which proca synth did not write; --force only "
                                                       "replaces a synth output, remove the folder yourself");
        }
      }
      for (const fs::directory_entry& e : fs::directory_iterator(options.out)) fs::remove_all(e.path());
      return false;
    }
    if (same && !complete) return true;
    throw InputError::InFile(options.out.string(), same ? "already holds this benchmark (use --force to render it again)"
                                                  : "is not empty (use --force to replace its contents)");
  }
  fs::create_directories(options.out, ec);
  if (ec) throw InputError::InFile(options.out.string(), "cannot create folder: " + ec.message());
  return false;
}

void WriteManifest(const fs::path& out, const json& canonical, bool complete, const json& summary = {}) {
  json m = {{"options", canonical}, {"complete", complete}};
  if (!summary.is_null()) m["summary"] = summary;
  WriteFileAtomically(out / kManifestName, m.dump(2) + "\n");
}

// The preset with the options' overrides, after checking them.
Preset ResolvePreset(const SynthOptions& options) {
  Preset preset = synth::GetPreset(options.preset);
  if (options.out.empty()) throw InputError("an output folder is required (--out)");
  if ((options.width > 0) != (options.height > 0)) throw InputError("give both --width and --height, or neither");
  if (options.width > 0) {
    if (options.width < 64 || options.height < 48 || options.width > 4096 || options.height > 4096) {
      throw InputError("image size must be between 64x48 and 4096x4096");
    }
    preset.width = options.width;
    preset.height = options.height;
  }
  if (options.reference_frames < 0 || options.train_frames < 0 || options.query_spacing_m < 0 ||
      options.gps_noise_m < 0) {
    throw InputError("frame counts, spacing and GPS noise must not be negative");
  }
  if (options.reference_frames > 0) preset.reference_frames = options.reference_frames;
  if (options.query_spacing_m > 0) preset.query_spacing_m = options.query_spacing_m;
  if (options.train_frames > 0) preset.train_frames = options.train_frames;
  if (preset.train_frames < 2) throw InputError("--train-frames must be at least 2 (occluded and clear)");
  if (!(options.occluded_share > 0 && options.occluded_share < 1)) {
    throw InputError("--occluded-share must be in (0, 1)");
  }
  if (options.threads < 1) throw InputError("--threads must be at least 1");
  for (int wanted : options.slices) {
    std::string known;
    bool found = false;
    for (const Section& s : preset.slices) {
      found |= s.slice == wanted;
      known += (known.empty() ? "" : " ") + std::to_string(s.slice);
    }
    if (!found) {
      throw InputError("--slices " + std::to_string(wanted) + ": the " + options.preset + " preset has slices " + known);
    }
  }
  return preset;
}

bool IsSelected(const SynthOptions& options, int slice) {
  return options.slices.empty() || std::find(options.slices.begin(), options.slices.end(), slice) != options.slices.end();
}

// Every image to render, grouped in contexts (one drive over one section).
struct RenderPlan {
  std::vector<Context> contexts;
  std::vector<Job> jobs;
};

// The reference traversal (condition A) of each slice, each query domain's
// traversal of each slice, and one traversal per domain of the training
// section; both cameras of the rig at every position. A slice that
// --slices leaves out still counts its frames, so that the names of the
// rendered ones are those of a whole render.
RenderPlan PlanImages(const SynthOptions& options, const Preset& preset, const synth::World& world,
                      const std::vector<Section>& slices, const synth::CameraRig& rig,
                      const std::map<char, Drive>& drives, const std::map<char, Drive>& train_drives) {
  const std::vector<Condition>& conditions = synth::AllConditions();
  const Section& train_section = world.sections.front();
  RenderPlan plan;
  std::vector<Context>& contexts = plan.contexts;
  std::vector<Job>& jobs = plan.jobs;
  std::map<const Drive*, int> frame_counters;
  const auto add_frames = [&](const Context& ctx, Job::Role role, std::vector<double> positions) {
    if (role != Job::kTrain && !IsSelected(options, ctx.section->slice)) {
      frame_counters[ctx.drive] += static_cast<int>(positions.size());
      return;
    }
    const std::size_t ci = contexts.size();
    contexts.push_back(ctx);
    int& counter = frame_counters[ctx.drive];
    for (std::size_t k = 0; k < positions.size(); ++k) {
      const double s = positions[k];
      const Pose rig_pose = ctx.drive->RigPose(world.route, s);
      const long long ts = ctx.drive->TimestampUs(s);
      for (int cam = 0; cam < 2; ++cam) {
        Job job{role, ci, s, cam, counter, role == Job::kTrain && k % 2 == 0,
                synth::ImageName(counter, cam, ts), rig.rig_to_camera[cam] * rig_pose, 0, {}, {}};
        if (role != Job::kTrain) {
          const fs::path dir = synth::SliceDir(options.out, ctx.section->slice);
          const char* sub = role == Job::kDatabase ? "database" : "query";
          job.image = dir / sub / job.name;
          job.mask = dir / "masks" / sub / synth::MaskName(job.name);
        }
        jobs.push_back(std::move(job));
      }
      ++counter;
    }
  };
  const Drive& reference = drives.at('A');
  for (const Section& sec : slices) {
    Rng rng(options.seed, 60 + static_cast<std::uint64_t>(sec.slice));
    std::vector<double> ref;
    const double step = (sec.s1 - sec.s0) / preset.reference_frames;
    for (int k = 0; k < preset.reference_frames; ++k) ref.push_back(sec.s0 + (k + 0.5) * step + rng.Uniform(-0.1, 0.1) * step);
    add_frames({&conditions[0], &reference, &sec, Job::kDatabase}, Job::kDatabase, ref);
  }
  for (char domain : preset.query_domains) {
    const Drive& drive = drives.at(domain);
    for (const Section& sec : slices) {
      Rng rng(options.seed, 70 + static_cast<std::uint64_t>(domain) * 100 + static_cast<std::uint64_t>(sec.slice));
      std::vector<double> q;
      for (double s = sec.s0 + rng.Uniform(0.2, 0.8) * preset.query_spacing_m; s < sec.s1;
           s += preset.query_spacing_m * rng.Uniform(0.9, 1.1)) {
        q.push_back(s);
      }
      add_frames({drive.condition, &drive, &sec, Job::kQuery}, Job::kQuery, q);
    }
  }
  for (const Condition& c : conditions) {
    const Drive& drive = train_drives.at(c.domain);
    std::vector<double> t;
    const double step = (train_section.s1 - train_section.s0) / preset.train_frames;
    for (int k = 0; k < preset.train_frames; ++k) t.push_back(train_section.s0 + (k + 0.5) * step);
    add_frames({&c, &drive, &train_section, Job::kTrain}, Job::kTrain, t);
  }
  return plan;
}

// Renders the images of context `ci` that are not on disk yet (resume:
// an image counts as done when its image and mask both exist), the
// context's shadow map shared by them; `done` counts finished images.
void RenderContextImages(const SynthOptions& options, const Preset& preset, const synth::World& world,
                         const synth::CameraRig& rig, const std::vector<Context>& contexts, std::size_t ci,
                         std::vector<Job>* all_jobs, std::size_t* done_count, const SynthProgress& progress) {
  std::vector<Job>& jobs = *all_jobs;
  std::size_t& done = *done_count;
  const std::size_t total = jobs.size();
  const fs::path train_root = options.out / "training" / "CMU_urban";
  const auto train_dir = [&](const Job& job, bool occluded) {
    return train_root / (std::string("train") + contexts[job.context].condition->domain + (occluded ? "O" : ""));
  };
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
        const fs::path msk = train_root / "masks" / synth::MaskName(job.name);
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
  if (todo.empty()) return;
  const Context& ctx = contexts[ci];
  RenderContext rc;
  synth::BuildContext(world, ctx, preset.shadow_resolution_m, options.seed, ctx.role != Job::kTrain, &rc);
  std::mutex progress_mutex;
  ParallelFor(todo.size(), options.threads, [&](std::size_t k) {
    Job& job = jobs[todo[k]];
    const double t = (job.s - ctx.section->s0) / ctx.drive->speed_mps;
    std::vector<synth::SceneObject> dynamic =
        ctx.role == Job::kTrain ? (job.forced_occluder ? synth::ForcedOccluders(world, job.s, ctx.drive->seed)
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
      job.image = train_dir(job, img.occlusion > options.occluded_share) / job.name;
      job.mask = train_root / "masks" / synth::MaskName(job.name);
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

}  // namespace

std::vector<std::string> SynthPresetNames() { return {"tiny", "small", "full"}; }

SynthSummary RenderSyntheticBenchmark(const SynthOptions& options, const SynthProgress& progress) {
  const auto t_start = std::chrono::steady_clock::now();
  const Preset preset = ResolvePreset(options);
  const json canonical = CanonicalOptions(options, preset);
  SynthSummary summary;
  summary.resumed = PrepareOutput(options, canonical);
  WriteManifest(options.out, canonical, false);

  // The world: the training section first, then the benchmark's slices.
  std::vector<Section> sections;
  sections.push_back({Area::kUrban, 0, preset.train_length_m});
  for (const Section& s : preset.slices) sections.push_back(s);
  // Texels per metre: enough for the image size, capped so that the full
  // preset's thousand facades stay within a few GB.
  const float density = std::clamp(50.0f * preset.width / 512.0f, 16.0f, 64.0f);
  const synth::World world = synth::BuildWorld(sections, options.seed, density, options.threads);
  const std::vector<Section> all_slices(world.sections.begin() + 1, world.sections.end());
  std::vector<Section> slices;  // those rendered (--slices)
  for (const Section& s : all_slices) {
    if (IsSelected(options, s.slice)) slices.push_back(s);
  }
  const synth::CameraRig rig = synth::CameraRig::Cmu(preset.width, preset.height);

  // One drive per condition over the slices, and one per domain over the
  // training section (a different day, so different traffic and light).
  const std::vector<Condition>& conditions = synth::AllConditions();
  std::map<char, Drive> drives, train_drives;
  for (const Condition& c : conditions) {
    drives.emplace(c.domain, Drive::Make(c, options.seed, c.IsReference()));
    train_drives.emplace(c.domain, Drive::Make(c, options.seed ^ 0x5eed7a1full, false));
  }

  RenderPlan plan = PlanImages(options, preset, world, all_slices, rig, drives, train_drives);
  const std::vector<Context>& contexts = plan.contexts;
  std::vector<Job>& jobs = plan.jobs;
  // Render, one context at a time (its shadow map is shared by its images).
  std::size_t done = 0;
  if (progress) progress(0, jobs.size());
  for (std::size_t ci = 0; ci < contexts.size(); ++ci) {
    RenderContextImages(options, preset, world, rig, contexts, ci, &jobs, &done, progress);
  }

  synth::WriteBenchmarkFiles(options, preset, world, rig, slices, contexts, jobs, &summary);
  synth::WriteContactSheetFor(options, preset, world, rig, slices, drives, jobs);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  WriteManifest(options.out, canonical, true,
                {{"reference_images", summary.reference_images}, {"query_images", summary.query_images},
                 {"training_images", summary.training_images}, {"slices", summary.slices}});
  return summary;
}

}  // namespace proca
