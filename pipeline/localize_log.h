// The log `proca localize` writes, one JSON line per query (name, status,
// candidates, pose, errors, stage times), with its settings recorded
// beside it so that a resumed run cannot mix two runs; and reading it back
// (per query its top-ranked candidate: the copy protocol's answer and the
// figures' pair).
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geometry/pose.h"

namespace proca {

struct LoggedRetrieval {
  std::string query;
  std::vector<std::string> candidates;  // best first; empty when the query got none
  std::size_t line = 0;       // in the log, for error messages
};

// Throws InputError "LOG:LINE: ..." for a line that is not a localize record.
std::vector<LoggedRetrieval> ReadLoggedRetrievals(const std::filesystem::path& log);

// A pose as the log holds it: {"q": [w, x, y, z], "t": [x, y, z]}.
nlohmann::json PoseJson(const Pose& pose);
// The "pose" of a log line; nullopt for a query that has none.
std::optional<Pose> PoseFromJson(const nlohmann::json& line);

// Valid lines of an earlier run's log, by query name. A line cut by an
// interruption is dropped (and the log rewritten without it).
std::map<std::string, nlohmann::json> ResumeLog(const std::filesystem::path& log);

// Refuses (InputError naming every difference) to resume `log` under other
// settings than those it was written with (LOG.settings.json), then
// records the current ones.
// Where two settings records differ: "key.sub BEFORE (now NOW)", one per
// differing leaf, keys joined by dots; a key one of them lacks is "none".
void SettingsDifferences(const nlohmann::json& before, const nlohmann::json& now, const std::string& prefix,
                         std::vector<std::string>* out);
// Those differences joined by ", " for a message; empty when there are none.
std::string SettingsDifferenceText(const nlohmann::json& before, const nlohmann::json& now);

void CheckResumeSettings(const std::filesystem::path& log, bool resuming, const nlohmann::json& settings);

}  // namespace proca
