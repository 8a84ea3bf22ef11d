// Training a PROCA run (`proca train`): the loop, its logs, PNG grids and
// resumable checkpoints. No LibTorch in this header.
//
// A run folder holds
//   model.json            the model spec and the training options
//   losses.jsonl          every loss term of every iteration
//   checkpoints/iter-N.pt every network, every optimiser state, the
//                         iteration and the RNG states (the last K kept)
//   grids/iter-N.png      inputs, translations, cycles, reconstructions and
//                         the rotated (geometry) output, one row per pair
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "learning/checkpoint_selection.h"
#include "learning/place_labels.h"
#include "learning/proca_config.h"
#include "learning/training_data.h"

namespace proca {

struct ProcaTrainOptions {
  std::filesystem::path data, out;
  std::string profile = "cpu";
  // full (PROCA), A, O or all. Empty: the measured best for the run's
  // supervision (DefaultProcaVariant); a resumed run keeps its checkpoint's.
  std::string variant;
  int batch_pairs = 0;    // unpaired pairs per iteration; 0: the profile's
  int iterations = 2000;  // total, counting the iterations of a resumed run
  bool resume = false;
  int checkpoint_every = 250, keep_checkpoints = 3;
  int grid_every = 250;   // 0: no grids
  std::string device = "cpu";  // or "cuda" when the linked LibTorch has it
  int threads = 2;
  std::uint64_t seed = 1;
  TrainingSetOptions subset;
  ProcaLossWeights weights;
  ProcaOptimiser optimiser;
  // Place labels for the contrastive place term (weights.place_contrastive);
  // labels.enabled = false is the paper's training.
  PlaceLabelOptions labels;
  // 1 m / 10 deg (2 frames), graded at half the rule: over two worlds' six
  // slices, mean R@1 83.3 -> 84.6 and the copied top-1 within (0.5 m, 5 deg)
  // 15.0 -> 15.6 against every positive alike (docs/commands/train.md).
  PlaceRule place_rule = {1, 10, 2, 0.5};
  PlaceMining place_mining;
  PlaceRecolour place_recolour;
  ProcaPlaceSupervision place;
  // Held-out scoring of every checkpoint (checkpoint_selection.h); the
  // best one is the run's model.
  CheckpointSelectionOptions selection;
};

struct ProcaIteration {
  int iteration = 0, total = 0;
  std::map<std::string, double> losses;
};

struct ProcaTrainSummary {
  int first_iteration = 0, last_iteration = 0;  // this invocation trained (first, last]
  std::string variant;         // the variant trained (the default resolved)
  std::string place_source;    // the place labels used; empty: none (paper's losses only)
  std::size_t place_anchors = 0;  // images with a same-place image in another domain
  double seconds = 0, iterations_per_second = 0;
  std::filesystem::path checkpoint;  // the last one written
  // With selection: the held-out set's size and the checkpoint selected
  // (its iteration and held-out Recall@1, %).
  std::size_t held_out_images = 0, held_out_queries = 0;
  std::filesystem::path selected;
  int selected_iteration = 0;
  double selected_recall = 0;
  std::map<std::string, double> first_losses, last_losses;  // means over the first / last 20 iterations
};

struct ProcaTrainCallbacks {
  // Before the first iteration: the variant trained, the place labels in
  // use (empty: none) and how many images have a same-place image in
  // another domain.
  std::function<void(const std::string&, const std::string&, std::size_t)> supervision;
  std::function<void(std::size_t, std::size_t)> loading;  // images read
  std::function<void(const ProcaIteration&)> iteration;
  // With selection, after each checkpoint is scored: its iteration, its
  // held-out Recall@1 (%) and whether it is now the selected one.
  std::function<void(int, double, bool)> selection;
  // With selection, once the split is made: what is held out.
  std::function<void(const HeldOutSet&)> held_out;
};

// Trains (or resumes) a run. Throws InputError for bad data, an existing
// run without --resume, or a checkpoint that does not match the options.
ProcaTrainSummary TrainProca(const ProcaTrainOptions& options, const ProcaTrainCallbacks& callbacks = {});

// The variant of a run that does not name one: "all" when it trains the
// contrastive place term (with place labels the translation losses did not
// pay for retrieval: docs/commands/index-and-recall.md), "full" (PROCA as
// the paper trains it) when it does not.
std::string DefaultProcaVariant(bool contrastive_place_term);

// The spec a run's options and data give (what TrainProca trains).
ProcaModelSpec SpecFor(const ProcaTrainOptions& options, const TrainingSet& set);

// A run folder's checkpoints, oldest first (their names sort by iteration).
std::vector<std::filesystem::path> Checkpoints(const std::filesystem::path& run);

// The newest checkpoint of a run folder; empty if there is none.
std::filesystem::path LatestCheckpoint(const std::filesystem::path& run);

}  // namespace proca
