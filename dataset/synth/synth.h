// `proca synth`: renders the embedded benchmark, a geo-tagged CMU-Seasons
// style world under the twelve conditions with dynamic occluders and exact
// ground truth, written in the Extended CMU-Seasons layout (docs/cmu-seasons.md)
// plus a PROCA training split. Same options and seed, same bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace proca {

struct SynthOptions {
  std::string preset = "small";  // tiny | small | full
  std::uint64_t seed = 1;
  std::filesystem::path out;
  bool force = false;        // replace a non-empty folder
  int width = 0, height = 0; // 0: the preset's
  int reference_frames = 0;  // per camera and slice; 0: the preset's
  double query_spacing_m = 0;
  int train_frames = 0;      // per domain and camera
  // Only these of the preset's slices are rendered (empty: all); the world
  // is still the whole preset's, so a slice comes out as in a full render.
  std::vector<int> slices;
  double gps_noise_m = 0;    // sigma of the noise added to gps.txt
  double occluded_share = 0.02;  // an image is "occluded" above this mask share
  int threads = 2;
};

std::vector<std::string> SynthPresetNames();

struct SynthSummary {
  std::size_t reference_images = 0, query_images = 0, training_images = 0;
  std::size_t occluded_queries = 0;
  std::vector<int> slices;
  double seconds = 0;
  bool resumed = false;
};

// `progress(done, total)` is called as images are written. Throws
// InputError for bad options, an unknown preset, an unwritable or non-empty
// output folder (unless `force`). An interrupted run resumes: images already
// written are kept.
using SynthProgress = std::function<void(std::size_t done, std::size_t total)>;
SynthSummary RenderSyntheticBenchmark(const SynthOptions& options, const SynthProgress& progress = {});

}  // namespace proca
