// The options of `proca localize`, shared by the command and its steps
// (query_candidates.h, frame_localization.h).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

#include "localization/query_localizer.h"
#include "localization/sequence_prior.h"
#include "pipeline/query_shard.h"
#include "retrieval/view_shift.h"

namespace proca {

struct LocalizeOptions {
  std::filesystem::path map, dataset, queries, query_images, truth, out, log, report, index;
  int slice = -1;
  std::string retrieval = "oracle";  // index, oracle or exhaustive
  std::string mode = "refine";       // refine or copy
  int top_k = 10;
  bool same_camera = false;
  ShiftRerankOptions rerank;  // --rerank K: a proca index's candidates re-ranked by the aligned place maps
  bool no_fallback = false;  // leave copied top-1 poses out of the submission
  double oracle_max_angle_deg = 60;
  std::size_t limit = 0;
  int query_stride = 1;
  QueryShard shard;  // --shard I/N: this run's part of the selection
  bool sequence = false;
  SequencePriorOptions prior;
  // --prior FILE: a position prior per query (position_priors.h), in the
  // map's frame or, with prior_wgs84, as latitude, longitude, height.
  std::filesystem::path prior_file;
  bool prior_wgs84 = false;
  bool rig = false;
  std::filesystem::path rig_file;
  SiftOptions sift;
  LocalizerOptions localizer;

  // A rig file implies --rig.
  bool UsesRig() const { return rig || !rig_file.empty(); }
};

}  // namespace proca
