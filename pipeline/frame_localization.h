// The fine stage of `proca localize` for one frame: each query's
// candidates (narrowed by the sequence prior), its SIFT features matched
// to their 3D points, RANSAC PnP and refinement (or the top-1 pose in copy
// mode), the checks against the prior, and with a rig the frame's cameras
// localized together. Every query becomes one JSON line of the log
// (localize_log.h).
#pragma once

#include <map>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "geometry/camera.h"
#include "localization/query_rig.h"
#include "localization/sequence_prior.h"
#include "mapping/map_store.h"
#include "mapping/point_cloud.h"
#include "pipeline/localize_options.h"
#include "pipeline/query_candidates.h"
#include "pipeline/query_set.h"

namespace proca {

// The camera for the image as it is on disk: intrinsics given for another
// resolution of the same aspect are rescaled. Throws InputError for an
// unreadable or truncated image, or one of another aspect ratio.
Camera CameraForImage(const QueryItem& q);

// What every frame of a run is localized with.
struct FrameContext {
  const LocalizeOptions& options;
  const ReferenceMap& map;
  CandidateSource& candidates;
  SequencePrior* sequence = nullptr;         // with --sequence: fed the run's fixes
  const MapSpatialIndex* spatial = nullptr;  // with --sequence or --rig
  const QueryRig* rig = nullptr;             // with --rig
  // With a rig: every query of the slice or list (whatever --query-stride
  // and --limit select) by its time, for the cameras a frame lends.
  const std::multimap<double, const QueryItem*>* partners = nullptr;
  // With --prior FILE: each query's prior by file name (it takes the place
  // of the sequence's prediction where both exist).
  const std::map<std::string, PositionPrior>* given_priors = nullptr;
};

struct FrameMember {
  const QueryItem* query;
  double time_s;
  const nlohmann::json* done;  // its line from an earlier run, or null
};

// Localizes the members of one frame (one query, or with a rig the queries
// that share a time) that have no line yet, in order; the done ones only
// feed the prior. Returns the new lines with their queries, once the rig
// has had its say.
std::vector<std::pair<const QueryItem*, nlohmann::json>> LocalizeFrame(const std::vector<FrameMember>& frame,
                                                                       const FrameContext& context);

}  // namespace proca
