// What a localizer is set up with: where a query's candidate reference
// images come from, whether their poses are refined or the first one's is
// copied, and every threshold of the fine stage, the sequence prior and the
// re-ranking, as typed fields with their units. The command line's
// strings map onto these enums once (NameOf / the ...Named functions).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "localization/query_localizer.h"
#include "localization/query_rig.h"
#include "localization/sequence_prior.h"
#include "localization/sift_features.h"
#include "retrieval/view_shift.h"

namespace proca {

// Where a query's candidates come from.
enum class CandidateRetrieval {
  kIndex,       // the top-k of a retrieval index (Retriever)
  kOracle,      // the reference images nearest the query's ground truth (diagnosis; needs Query::truth)
  kExhaustive,  // every reference image, unranked (small maps)
  kPairs,       // the query's own list (Query::candidates; e.g. an hloc pairs file), in its order
};

// What becomes of the candidates.
enum class PoseMode {
  kRefine,  // SIFT matched to the candidates' 3D points, RANSAC PnP, refinement
  kCopy,    // the first candidate's pose (the retrieval-only protocol)
};

struct LocalizerConfig {
  CandidateRetrieval retrieval = CandidateRetrieval::kIndex;
  PoseMode mode = PoseMode::kRefine;
  int top_k = 10;            // candidates per query
  bool same_camera = false;  // index and oracle: only reference images of the query's camera key
  // A PROCA index's first rerank.k candidates re-ordered by their place
  // maps aligned to the query's (0: off).
  ShiftRerankOptions rerank;
  double oracle_max_angle_deg = 60;  // oracle: largest viewing-direction difference
  SiftOptions sift;                  // the query's features
  LocalizerOptions fine;             // matching, RANSAC thresholds (px), refinement, threads
  // The sequence prior's radii and speeds (SequenceLocalizer); its radius_m
  // is also how far from every reference camera a rig's or a prior's pose
  // may lie before it is off the map.
  SequencePriorOptions prior;
  // With a rig, LocalizeFrame localizes a frame's cameras together where
  // one fails alone: each camera's pose on the rig by camera key.
  std::optional<QueryRig> rig;
};

// The command line's names: "index", "oracle", "exhaustive", "pairs"; "refine", "copy".
std::string_view NameOf(CandidateRetrieval retrieval);
std::string_view NameOf(PoseMode mode);
// Throws InputError naming the known ones for another name.
CandidateRetrieval CandidateRetrievalNamed(const std::string& name);
PoseMode PoseModeNamed(const std::string& name);
std::vector<std::string> CandidateRetrievalNames();
std::vector<std::string> PoseModeNames();

// Throws InputError for settings that mean nothing together (the same
// messages the command line prints for its flags).
void CheckLocalizerConfig(const LocalizerConfig& config);

}  // namespace proca
