// Weak place supervision for PROCA's place code: which training images show
// the same place, from one of two sources.
//
//   poses           a pose list in the CMU ground-truth format (bare image
//                   names), e.g. what `proca synth` writes beside its label
//                   file (kTrainingPosesFile) or CMU-Seasons' published poses
//                   of the training slices. Same place: centres within
//                   max_distance_m and viewing directions within
//                   max_angle_deg.
//   aligned frames  domain folders whose k-th images show the same place
//                   (Nordland's seasons): the frame's sorted position is its
//                   label; same place within +-frames.
//
// Pairs farther apart than twice the rule are negatives; pairs in between
// are neither (a place 7 m on is neither the same nor clearly another).
#pragma once

#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "learning/training_data.h"

namespace proca {

// Positives are what should look the same, tighter than the recall
// tolerance (5 m, 30 deg): training at 5 m / 30 deg taught the code to equate
// views that share little. Over two worlds' six slices the mean R@1 rose
// from 72.5 (5 m / 30 deg) to 77.2 (2 m / 15 deg) to 80.3 at 1 m / 10 deg,
// which leaves a training frame's neighbours 1.9 m along the route out of
// both sets (README).
struct PlaceRule {
  double max_distance_m = 1, max_angle_deg = 10;  // posed labels
  int frames = 2;                                  // aligned frames
  // > 0: graded targets (PlaceTarget) of this width, in units of the rule;
  // 0: every positive counts alike and pairs in between are left out.
  double grading = 0;
};

// +1 same place, -1 another place, 0 neither (or unlabelled).
int PlaceRelation(const PlaceLabel& a, const PlaceLabel& b, const PlaceRule& rule);

// The graded target of a pair that is not a negative: exp(-(u^2 + v^2) /
// (2 g^2)) with u the distance over max_distance_m (or the frame gap over
// frames), v the angle over max_angle_deg and g = rule.grading; 0 for
// negatives and unlabelled pairs. A positive 0.2 m away then outweighs one
// 0.9 m away, so the code learns to order the frames of one place, which
// is what the copy protocol's tight thresholds ask of it.
double PlaceTarget(const PlaceLabel& a, const PlaceLabel& b, const PlaceRule& rule);

// Another place that looks most like this one: within `scale` times the
// rule's distance (or frames), viewing the same way, yet a negative.
bool IsHardNegative(const PlaceLabel& a, const PlaceLabel& b, const PlaceRule& rule, double scale);

// Hard-negative mining for the contrastive batch: each anchor after the
// first is, with probability `share`, a hard negative of an anchor already
// drawn (IsHardNegative at `scale`) instead of a uniform draw — places a
// few metres on along the route are what retrieval confuses, and uniform
// batches almost never hold two of them. With a graded rule the draw is
// any other place within `scale` times the rule, positives included: the
// graded targets then rank them.
struct PlaceMining {
  double share = 0;
  double scale = 4;
};

// Colour augmentation of the contrastive batch: each image is, with
// probability `share`, given one colour region repainted in a random colour
// (RegionRecolour, width uniform in [0.1, 0.4]). Seasons repaint whole
// materials — grass under snow, leaves turning — while the layout stays,
// and the urban training images show few of them. Off by default: alone,
// on both synthetic worlds it mends the snowy park but costs the urban
// slice, overcast foliage and, over two training seeds, the mean R@1; its
// use is as the second member of a pair beside a plain run (`proca demo
// --recolour-member`, `--proca-ensemble`), whose codes fail elsewhere
// (docs/commands/index-and-recall.md).
struct PlaceRecolour {
  double share = 0;
};

struct PlaceLabelOptions {
  // Pose file; empty: DIR/kTrainingPosesFile when it exists.
  std::filesystem::path poses;
  // >= 0: label domain folders by frame position instead (positives within
  // +- this many frames).
  int aligned_frames = -1;
  bool enabled = true;  // false: no labels at all (the paper's training)
};

// Labels the images of `set` (set->places, set->place_source). With poses,
// every image must have one (the error names the first that has none).
// Throws InputError for a bad pose file, aligned frames on a label-file
// layout (its clear / occluded split breaks the alignment) or both sources.
void LoadPlaceLabels(const PlaceLabelOptions& options, TrainingSet* set);

// The images of one contrastive batch: `places` anchors, each followed by
// one image of the same place from another domain, and the relation of
// every pair (row-major, 2P x 2P, diagonal 0); with a graded rule also
// every pair's PlaceTarget (same layout; empty otherwise).
struct PlaceBatch {
  std::vector<TrainingSample> samples;
  std::vector<std::int8_t> relation;
  std::vector<float> target;
};

// Draws PlaceBatches. Crops are random as in PairSampler; no flips (a
// mirrored street is another place). Deterministic for a seed.
class PlaceSampler {
 public:
  // Crops of crop_size from images resized to load_size.
  PlaceSampler(const TrainingSet& set, int load_size, int crop_size, const PlaceRule& rule, std::uint64_t seed,
               const PlaceMining& mining = {}, const PlaceRecolour& recolour = {});
  // Images with a same-place image in another domain.
  std::size_t Anchors() const { return anchors_.size(); }
  PlaceBatch Next(int places);

  std::string State() const;
  void SetState(const std::string& state);

 private:
  TrainingSample Sample(int domain, int index);

  const TrainingSet& set_;
  PlaceRule rule_;
  PlaceMining mining_;
  PlaceRecolour recolour_;
  int load_size_, crop_size_;
  std::vector<std::pair<int, int>> anchors_;                       // (domain, index)
  std::vector<std::vector<std::pair<int, int>>> positives_;        // per anchor
  std::vector<std::vector<std::size_t>> hard_negatives_;           // per anchor: anchor indices (mining only)
  std::mt19937_64 rng_;
};

}  // namespace proca
