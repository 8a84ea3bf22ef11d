// --shard I/N: the I-th of N disjoint, deterministic parts of the queries a
// `localize` or `baseline colmap` run selects, for fanning one slice out
// over a cluster's job array, and `proca merge` joining the parts again.
//
// The rule works on units that must stay whole for the parts to compute
// exactly what one run computes: a query alone, a rig frame (the cameras of
// one time), or with --sequence a stretch of the traversal whose queries
// are at most the prior's max gap apart (the prior of a query comes only
// from the queries of its stretch). Units in order (by name for queries,
// else by time) each go to the part with the fewest queries so far, the
// lowest index on a tie; for single queries that is every Nth name from
// the I-th, the rule of --query-stride.
//
// Each part records what it is beside its output (OUT.shard.json): the
// part, the size and fingerprint of the whole selection, the run's result
// settings and its queries with their places in the whole selection.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace proca {

struct QueryShard {
  int index = 0;  // 0 <= index < count
  int count = 1;

  bool IsWhole() const { return count == 1; }
  std::string ToString() const { return std::to_string(index) + "/" + std::to_string(count); }
};

// "I/N" with 0 <= I < N; InputError naming --shard otherwise.
QueryShard ParseQueryShard(const std::string& text);

enum class ShardUnit { kQuery, kFrame, kStretch };
const char* ShardUnitName(ShardUnit unit);

// The positions (ascending) of the queries of `shard` among `names` (the
// whole selection, in its order). `times` (seconds; for kFrame and
// kStretch, one per name) order the units in time; a kStretch ends where
// the next query is more than `max_gap_s` later.
std::vector<std::size_t> ShardPositions(const std::vector<std::string>& names, const std::vector<double>& times,
                                        ShardUnit unit, double max_gap_s, const QueryShard& shard);

// Fingerprint of a selection: its names in order.
std::uint64_t SelectionFingerprint(const std::vector<std::string>& names);

struct ShardRecord {
  std::string command;  // "localize" or "baseline colmap"
  QueryShard shard;
  ShardUnit unit = ShardUnit::kQuery;
  std::size_t selection_queries = 0;
  std::uint64_t selection_fingerprint = 0;
  nlohmann::json settings;                // what the results depend on, the part excluded
  std::vector<std::string> queries;       // this part's names, in selection order
  std::vector<std::size_t> positions;     // their places in the whole selection
  // localize: where the part's log was written (absolute), its content's
  // fingerprint when the part finished, and whether fallbacks were left
  // out of the submission; merge reads the log there and checks all three.
  std::filesystem::path log;
  std::uint64_t log_fingerprint = 0;
  bool no_fallback = false;
};

std::filesystem::path ShardRecordPath(const std::filesystem::path& out);
// The record of `shard` cut from `names` (the whole selection).
ShardRecord MakeShardRecord(const std::string& command, const QueryShard& shard, ShardUnit unit,
                            const std::vector<std::string>& names, const std::vector<std::size_t>& positions,
                            const nlohmann::json& settings);
// Written once the part's output is complete.
void WriteShardRecord(const std::filesystem::path& out, const ShardRecord& record);
std::string ShardRecordText(const ShardRecord& record);  // what WriteShardRecord writes
// InputError naming the file if it is missing or malformed.
ShardRecord ReadShardRecord(const std::filesystem::path& out);

}  // namespace proca
