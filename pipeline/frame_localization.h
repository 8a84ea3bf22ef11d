// `proca localize`'s frames through the library's localizer
// (proca/localizer.h): each query of a frame (one query, or with a rig the
// queries that share a time) becomes a Query, and each result one JSON
// line of the log (localize_log.h).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "localization/sequence_prior.h"
#include "mapping/map_store.h"
#include "proca/localizer.h"

namespace proca {

// What every frame of a run is localized with: one of the two localizers.
struct FrameContext {
  const ReferenceMap& map;
  const Localizer* localizer = nullptr;   // without --sequence
  SequenceLocalizer* sequence = nullptr;  // with --sequence
  // With a rig: every query of the slice or list (whatever --query-stride
  // and --limit select) by its time, for the cameras a frame lends.
  const std::multimap<double, const Query*>* partners = nullptr;
  // With --prior FILE: each query's prior by file name (it takes the place
  // of the sequence's prediction where both exist).
  const std::map<std::string, PositionPrior>* given_priors = nullptr;
};

struct FrameMember {
  const Query* query;
  double time_s;
  const nlohmann::json* done;  // its line from an earlier run, or null
};

// Localizes the members of one frame that have no line yet, in order; the
// done ones only feed the prior. Returns the new lines with their queries,
// once the rig has had its say.
std::vector<std::pair<const Query*, nlohmann::json>> LocalizeFrame(const std::vector<FrameMember>& frame,
                                                                       const FrameContext& context);

}  // namespace proca
