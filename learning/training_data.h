// PROCA's training data: appearance domains with or without occlusion, read
// from one of two layouts, and domain-balanced sampling of unpaired pairs.
//
//   PROCA layout   DIR/LABELS.json shaped like the authors' file,
//                  {"CMU_urban/trainA": [names...], "CMU_urban/trainAO": [...]},
//                  with the images at DIR/CMU_urban/trainA/NAME. A folder
//                  "train<X>O" is appearance <X> with occlusion.
//   domain folders DIR/<domain>/*.{jpg,png,ppm,bmp} and no label file (Nordland
//                  summer/winter): every folder is an appearance without
//                  occlusion, so the occlusion parts of PROCA stay inactive.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "learning/proca_config.h"

namespace proca {

struct TrainingSetOptions {
  // Per domain folder, keep the images whose sorted position is in
  // [first, last) — so that a dataset can be split into training and test
  // frames. last < 0: to the end.
  int first = 0, last = -1;
  // A domain the range leaves empty is dropped instead of refused (checking
  // on held-out frames, where the shorter occluded folders may run out).
  bool drop_emptied_domains = false;
};

// Where a training image was taken (place_labels.h fills these in).
struct PlaceLabel {
  bool posed = false;
  double centre[3] = {0, 0, 0};
  double axis[3] = {0, 0, 0};  // viewing direction (camera z) in the world
  int frame = -1;              // aligned frames: the sorted position in its folder
};

struct TrainingSet {
  std::filesystem::path root;
  std::vector<std::string> appearances;  // one-hot order
  std::vector<ProcaDomain> domains;
  std::vector<std::vector<std::filesystem::path>> images;  // per domain
  std::vector<int> first_position;  // per domain: sorted position of its first kept image
  bool occlusion_labels = false;
  // Where each image was taken (place_labels.h); empty when unlabelled.
  std::vector<std::vector<PlaceLabel>> places;
  std::string place_source;  // what the labels came from, for logs; empty when none

  std::size_t ImageCount() const;
};

// Throws InputError for a missing folder, a domain with no images, a label
// file that names an absent image (file and folder named), fewer than two
// appearance domains.
TrainingSet LoadTrainingSet(const std::filesystem::path& dir, const TrainingSetOptions& options = {});

// An 8-bit RGB square image, row-major, interleaved.
struct RgbImage {
  int size = 0;
  std::vector<std::uint8_t> rgb;
};

// Reads `path` and resizes it (area filter) to size x size, as the authors'
// loader does (no aspect ratio kept). Throws InputError naming the file.
RgbImage ReadTrainingImage(const std::filesystem::path& path, int size);
// The same resize for an interleaved RGB image in memory.
RgbImage ResizeRgb(const std::uint8_t* rgb, int width, int height, int size);

// Every image of the set at `size`, per domain. progress(done, total).
std::vector<std::vector<RgbImage>> ReadTrainingImages(
    const TrainingSet& set, int size, const std::function<void(std::size_t, std::size_t)>& progress = {});

// A colour region of an image repainted (PlaceSampler's augmentation): the
// pixels whose colour lies near the colour at (seed_x, seed_y) of the crop
// (fractions of its side) are shifted by the difference to `colour`, with
// a weight falling off as a Gaussian of width `width` in colour distance
// (colours in [-1, 1]), so that the region's texture is kept.
struct RegionRecolour {
  bool on = false;
  float seed_x = 0, seed_y = 0;
  float colour[3] = {0, 0, 0};
  float width = 0;
};

// One sampled training image with its augmentation.
struct TrainingSample {
  int domain = 0, index = 0;
  int crop_x = 0, crop_y = 0;
  bool flip = false;
  RegionRecolour recolour;
};

struct TrainingPair {
  TrainingSample x, y;
};

// Domain-balanced sampling: an appearance uniformly, then occluded or not
// uniformly among what that appearance has, then an image; y's appearance
// differs from x's. Deterministic for a seed; the state can be saved.
class PairSampler {
 public:
  PairSampler(const TrainingSet& set, const ProcaProfile& profile, std::uint64_t seed);
  TrainingPair Next();
  // A sample from a given domain (tests force each pair type with this).
  TrainingSample SampleFrom(int domain);

  std::string State() const;
  void SetState(const std::string& state);

 private:
  const TrainingSet& set_;
  int load_size_, crop_size_;
  bool flip_;
  std::vector<std::vector<int>> domains_of_appearance_;
  std::mt19937_64 rng_;
};

}  // namespace proca
