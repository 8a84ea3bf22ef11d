// Checkpoint selection inside the training data (`proca train --select-on`):
// the last stretch of the training route is held out of training, each
// checkpoint's place codes are scored on it, and the best checkpoint is the
// run's model. No LibTorch in this header.
//
// Why: the last checkpoint of a GAN-trained encoder on a CPU budget is a
// draw from a wandering trajectory; the held-out stretch has known poses, so
// which checkpoint retrieves best can be measured without touching the
// benchmark's slices.
//
// A run that selects holds, beside its checkpoints,
//   selection.json                    the held-out set, every checkpoint's
//                                     score and the one selected
//   checkpoints/selected-iter-N.pt    a copy of the selected checkpoint (the
//                                     pruning of iter-*.pt leaves it alone)
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "learning/place_labels.h"
#include "learning/training_data.h"

namespace proca {

struct CheckpointSelectionOptions {
  // Share of the training route held out (0: no selection; the newest
  // checkpoint is the model, as before).
  double share = 0;
};

// One held-out image.
struct HeldOutImage {
  std::filesystem::path path;
  int appearance = 0;
  PlaceLabel label;
};

// What the selection scores on.
struct HeldOutSet {
  std::vector<HeldOutImage> images;
  std::size_t references = 0;  // images of the first appearance: the database
  std::size_t queries = 0;     // images of the others with a same-place reference
  std::size_t dropped = 0;     // images left out of both sets: the margin between them
  // Which of `images` are scored as queries (the `queries` above), found once.
  std::vector<bool> is_query;
};

// Moves the last `share` of the route out of `set` (the images whose
// position along it is in the top `share`), and drops from training the
// images within `margin` of that stretch, so that no training image shows a
// held-out place. The route is the frame order for aligned frames (margin
// in frames: rule.frames) and, for posed labels, the centres' principal
// direction (margin: 2 * rule.max_distance_m, where negatives begin).
// Throws InputError for an unlabelled set, a share outside (0, 0.5], a
// domain the split would empty, or a held-out stretch without a query that
// has a same-place reference.
HeldOutSet HoldOutForSelection(TrainingSet* set, double share, const PlaceRule& rule);

// Recall@1 (%) of the held-out queries against the held-out references:
// `codes[i]` (unit vectors) is images[i]'s; a query's top-1 by inner product
// among the references of the first appearance is right when it is a
// same-place image under `rule` (PlaceRelation == 1), the run's own place
// rule: frames of one route position in other weather.
double HeldOutRecallAt1(const HeldOutSet& held_out, const std::vector<std::vector<float>>& codes,
                        const PlaceRule& rule);

// The selection's state, as selection.json holds it.
struct SelectionRecord {
  double share = 0;
  std::vector<std::pair<int, double>> scores;  // (iteration, held-out Recall@1)
  std::string checkpoint;                      // file in checkpoints/; empty before the first score
  int iteration = 0;
  double recall = -1;
};

// The run's selection.json, or nothing when the run has none. Throws
// InputError naming the file when it is unreadable, incomplete, or names a
// checkpoint outside checkpoints/ or one that is not there.
std::optional<SelectionRecord> ReadSelectionRecord(const std::filesystem::path& run);
// Writes it whole, with the held-out set's sizes and the rule beside it.
void WriteSelectionRecord(const std::filesystem::path& run, const SelectionRecord& record,
                          const HeldOutSet& held_out, const PlaceRule& rule);

// The checkpoint a run folder stands for: the selected one when the run
// selects (selection.json), else its newest. Empty if there is none.
// Throws InputError naming selection.json when it is unreadable or names a
// checkpoint that is not there.
std::filesystem::path ModelCheckpoint(const std::filesystem::path& run);

// The run's selection file.
std::filesystem::path SelectionFile(const std::filesystem::path& run);

}  // namespace proca
