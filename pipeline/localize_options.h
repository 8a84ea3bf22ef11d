// The options of `proca localize`: what only the command needs (paths, the
// selection, the resume log, shards) and the localizer's own settings,
// which LocalizerConfigOf turns into the library's config
// (proca/localizer_config.h).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

#include "localization/query_localizer.h"
#include "localization/sequence_prior.h"
#include "pipeline/query_shard.h"
#include "proca/localizer_config.h"
#include "retrieval/view_shift.h"

namespace proca {

struct LocalizeOptions {
  std::filesystem::path map, dataset, queries, query_images, truth, out, log, report, index;
  std::filesystem::path pairs;  // --retrieval pairs: hloc's pairs file (dataset/retrieval_pairs_io.h)
  int slice = -1;
  // As the flags name them (CandidateRetrievalNames, PoseModeNames); the
  // command compares only the enums they are parsed into.
  std::string retrieval_name = "oracle", mode_name = "refine";
  CandidateRetrieval retrieval = CandidateRetrieval::kOracle;
  PoseMode mode = PoseMode::kRefine;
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

// The localizer's settings among the options (the rig is loaded apart).
inline LocalizerConfig LocalizerConfigOf(const LocalizeOptions& o) {
  LocalizerConfig c;
  c.retrieval = o.retrieval;
  c.mode = o.mode;
  c.top_k = o.top_k;
  c.same_camera = o.same_camera;
  c.rerank = o.rerank;
  c.oracle_max_angle_deg = o.oracle_max_angle_deg;
  c.sift = o.sift;
  c.fine = o.localizer;
  c.prior = o.prior;
  return c;
}

}  // namespace proca
