// The checks MapBuildsResumesAndReports (cli_test.cc) runs on the one map it
// builds from the tiny preset, so that the slow part — a COLMAP
// triangulation — is done once for every command that needs a map. Each
// runs `proca` in-process; `data` is the synthetic dataset, `map` the map
// folder, both inside `dir`.
#pragma once

#include <string>

#include "support/temp_dir.h"

namespace proca::testing {

// index and recall: what they refuse to write over, bad descriptor
// parameters, output locks.
void CheckIndexAndRecallOnMap(const TempDir& dir, const std::string& data, const std::string& map);
// index --rerank-maps: the references' re-ranking maps kept with a PROCA
// index re-rank as the maps computed from the images do.
void CheckRerankMapsOnMap(const TempDir& dir, const std::string& data, const std::string& map);
// localize with one query image broken: the log, resuming, refusing other
// settings, copy mode. Sets *poses_file to the refine run's submission.
void CheckLocalizeOnMap(const TempDir& dir, const std::string& data, const std::string& map, std::string* poses_file);
// --provided-model: the slice as CMU-Seasons distributes it, read without COLMAP.
void CheckProvidedModel(const TempDir& dir, const std::string& data, const std::string& map);
// --prior: per-query position priors.
void CheckPriorsOnMap(const TempDir& dir, const std::string& data, const std::string& map);
// --sequence: queries in time order.
void CheckSequenceOnMap(const TempDir& dir, const std::string& data, const std::string& map);
// --rig: the two cameras of a frame together.
void CheckRigOnMap(const TempDir& dir, const std::string& data, const std::string& map);
// Rule 4 of docs/formats.md: inputs checked where they enter, errors named:
// out-of-range lengths, signed unsigned options, non-UTF-8 names, unknown
// manifest fields, cut-short references, missing ground truth, folder names.
void CheckInputsAtEntryOnMap(const TempDir& dir, const std::string& data, const std::string& map);
// The COLMAP peer on the same queries, then eval of both.
void CheckPeerAndEvalOnMap(const TempDir& dir, const std::string& data, const std::string& map,
                           const std::string& poses);

}  // namespace proca::testing
