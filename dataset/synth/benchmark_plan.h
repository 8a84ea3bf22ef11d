// The plan of a synthetic benchmark, shared by the renderer (synth.cc) and
// the writers of its files (benchmark_files.cc): presets, the images to
// render, and what one drive over one section needs.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "dataset/synth/conditions.h"
#include "dataset/synth/rasterizer.h"
#include "dataset/synth/synth.h"
#include "dataset/synth/traversal.h"
#include "dataset/synth/world.h"
#include "geometry/geodetic.h"
#include "geometry/pose.h"

namespace proca::synth {

// The ENU origin of the world: Pittsburgh, where CMU-Seasons was recorded.
inline const GeodeticPoint kOrigin{40.4406, -79.9959, 230.0};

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

// Throws InputError naming the known presets.
Preset GetPreset(const std::string& name);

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
  std::filesystem::path image, mask;  // final paths (training: set after rendering)
};

// Which drive over which section a group of jobs belongs to.
struct Context {
  const Condition* condition;
  const Drive* drive;
  const Section* section;
  Job::Role role;
};

// "database", "query", "train" (the manifest's "role").
const char* RoleName(Job::Role role);

// What rendering a Context's jobs needs, built once per Context.
struct RenderContext {
  Traffic traffic;
  ShadowMap shadows;
  std::vector<const SceneObject*> draw;  // static world + crowns in leaf + parked
};

void BuildContext(const World& world, const Context& ctx, float shadow_res, std::uint64_t seed,
                  bool with_traffic, RenderContext* rc);

// Frame-local traffic for the training split: a vehicle or pedestrian in
// each camera's view, so every domain has occluded and clear images.
std::vector<SceneObject> ForcedOccluders(const World& world, double s, std::uint64_t seed);

std::filesystem::path SliceDir(const std::filesystem::path& out, int slice);
std::string ImageName(int index, int camera, long long timestamp_us);
std::string MaskName(const std::string& image);

// The benchmark's text files: intrinsics, ground truth, test lists,
// conditions.json, gps.txt, the training label file and scene.ply.
void WriteBenchmarkFiles(const SynthOptions& options, const Preset& preset, const World& world, const CameraRig& rig,
                         const std::vector<Section>& slices, const std::vector<Context>& contexts,
                         const std::vector<Job>& jobs, SynthSummary* summary);
// contact-sheet.png: one place under the twelve conditions and the most
// occluded queries.
void WriteContactSheetFor(const SynthOptions& options, const Preset& preset, const World& world, const CameraRig& rig,
                          const std::vector<Section>& slices, const std::map<char, Drive>& drives,
                          const std::vector<Job>& jobs);

}  // namespace proca::synth
