#include "pipeline/query_shard.h"

#include <algorithm>
#include <numeric>
#include <sstream>

#include "core/input_error.h"
#include "core/text_io.h"

namespace proca {

namespace fs = std::filesystem;
using json = nlohmann::json;

QueryShard ParseQueryShard(const std::string& text) {
  const std::size_t slash = text.find('/');
  QueryShard s;
  bool ok = slash != std::string::npos && slash > 0 && slash + 1 < text.size();
  if (ok) {
    try {
      std::size_t used_i = 0, used_n = 0;
      s.index = std::stoi(text.substr(0, slash), &used_i);
      s.count = std::stoi(text.substr(slash + 1), &used_n);
      ok = used_i == slash && used_n == text.size() - slash - 1 && text[0] != '-' && text[0] != '+' &&
           text[slash + 1] != '+';
    } catch (const std::exception&) {
      ok = false;
    }
  }
  if (!ok || s.count < 1 || s.index < 0 || s.index >= s.count) {
    throw InputError("--shard " + text + ": give I/N with 0 <= I < N (the I-th of N parts, counted from 0)");
  }
  return s;
}

const char* ShardUnitName(ShardUnit unit) {
  switch (unit) {
    case ShardUnit::kQuery: return "query";
    case ShardUnit::kFrame: return "frame";
    case ShardUnit::kStretch: return "stretch";
  }
  return "query";
}

namespace {

ShardUnit ShardUnitFromName(const std::string& name, const fs::path& file) {
  for (ShardUnit u : {ShardUnit::kQuery, ShardUnit::kFrame, ShardUnit::kStretch}) {
    if (name == ShardUnitName(u)) return u;
  }
  throw InputError::InFile(file.string(), "unknown shard unit '" + name + "'");
}

// The units (lists of positions) in the order they are dealt out.
std::vector<std::vector<std::size_t>> Units(const std::vector<std::string>& names, const std::vector<double>& times,
                                            ShardUnit unit, double max_gap_s) {
  std::vector<std::size_t> order(names.size());
  std::iota(order.begin(), order.end(), 0);
  std::vector<std::vector<std::size_t>> units;
  if (unit == ShardUnit::kQuery) {
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return names[a] < names[b]; });
    for (std::size_t i : order) {
      if (!units.empty() && names[units.back().front()] == names[i]) {
        units.back().push_back(i);  // one name, one unit
      } else {
        units.push_back({i});
      }
    }
    return units;
  }
  if (times.size() != names.size()) throw InputError("shard: frames and stretches need one time per query");
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return times[a] != times[b] ? times[a] < times[b] : names[a] < names[b];
  });
  for (std::size_t i : order) {
    bool same = false;
    if (!units.empty()) {
      const double last = times[units.back().back()];
      same = unit == ShardUnit::kFrame ? times[i] == last : times[i] - last <= max_gap_s;
    }
    if (same) {
      units.back().push_back(i);
    } else {
      units.push_back({i});
    }
  }
  return units;
}

}  // namespace

std::vector<std::size_t> ShardPositions(const std::vector<std::string>& names, const std::vector<double>& times,
                                        ShardUnit unit, double max_gap_s, const QueryShard& shard) {
  std::vector<std::size_t> load(static_cast<std::size_t>(shard.count), 0);
  std::vector<std::size_t> kept;
  for (const std::vector<std::size_t>& u : Units(names, times, unit, max_gap_s)) {
    const std::size_t to = static_cast<std::size_t>(std::min_element(load.begin(), load.end()) - load.begin());
    load[to] += u.size();
    if (static_cast<int>(to) == shard.index) kept.insert(kept.end(), u.begin(), u.end());
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

std::uint64_t SelectionFingerprint(const std::vector<std::string>& names) {
  std::uint64_t h = kFnv1aOffset;
  for (const std::string& n : names) {
    h = Fnv1a64(n.data(), n.size(), h);
    h = Fnv1a64("\n", 1, h);
  }
  return h;
}

fs::path ShardRecordPath(const fs::path& out) { return out.string() + ".shard.json"; }

ShardRecord MakeShardRecord(const std::string& command, const QueryShard& shard, ShardUnit unit,
                            const std::vector<std::string>& names, const std::vector<std::size_t>& positions,
                            const json& settings) {
  ShardRecord r;
  r.command = command;
  r.shard = shard;
  r.unit = unit;
  r.selection_queries = names.size();
  r.selection_fingerprint = SelectionFingerprint(names);
  r.settings = settings;
  r.positions = positions;
  for (std::size_t p : positions) r.queries.push_back(names.at(p));
  return r;
}

std::string ShardRecordText(const ShardRecord& r) {
  json queries = json::array();
  for (std::size_t k = 0; k < r.queries.size(); ++k) queries.push_back({r.positions[k], r.queries[k]});
  const json j = {{"command", r.command},
                  {"shard", r.shard.ToString()},
                  {"unit", ShardUnitName(r.unit)},
                  {"selection", {{"queries", r.selection_queries}, {"fingerprint", std::to_string(r.selection_fingerprint)}}},
                  {"settings", r.settings},
                  {"queries", queries}};
  json k = j;
  if (!r.log.empty()) {
    k["log"] = {{"path", r.log.string()}, {"fingerprint", std::to_string(r.log_fingerprint)}};
    k["no_fallback"] = r.no_fallback;
  }
  return k.dump(1) + "\n";
}

void WriteShardRecord(const fs::path& out, const ShardRecord& r) { WriteFileAtomically(ShardRecordPath(out), ShardRecordText(r)); }

ShardRecord ReadShardRecord(const fs::path& out) {
  const fs::path file = ShardRecordPath(out);
  if (!fs::exists(file)) {
    throw InputError::InFile(file.string(), "missing: " + out.string() +
                                                " is not the output of a finished localize or baseline colmap run "
                                                "with --shard");
  }
  const json j = json::parse(ReadWholeFile(file), nullptr, false);
  ShardRecord r;
  try {
    if (!j.is_object()) throw std::runtime_error("not a JSON object");
    r.command = j.at("command").get<std::string>();
    r.shard = ParseQueryShard(j.at("shard").get<std::string>());
    r.unit = ShardUnitFromName(j.at("unit").get<std::string>(), file);
    // Counts as unsigned integers only: get<size_t>() would cast a float.
    const auto count = [](const json& v) {
      if (!v.is_number_unsigned()) throw std::runtime_error("expected a count, got " + v.dump());
      return v.get<std::size_t>();
    };
    r.selection_queries = count(j.at("selection").at("queries"));
    r.selection_fingerprint = std::stoull(j.at("selection").at("fingerprint").get<std::string>());
    r.settings = j.at("settings");
    if (j.contains("log")) {  // records from before it name no log: OUT.jsonl
      r.log = j.at("log").at("path").get<std::string>();
      r.log_fingerprint = std::stoull(j.at("log").at("fingerprint").get<std::string>());
      r.no_fallback = j.at("no_fallback").get<bool>();
    }
    for (const json& q : j.at("queries")) {
      r.positions.push_back(count(q.at(0)));
      r.queries.push_back(q.at(1).get<std::string>());
      if (r.positions.back() >= r.selection_queries) throw std::runtime_error("a query's place is past the selection");
    }
  } catch (const InputError& e) {
    throw InputError::InFile(file.string(), e.what());
  } catch (const std::exception& e) {
    throw InputError::InFile(file.string(), std::string("not a shard record: ") + e.what());
  }
  return r;
}

}  // namespace proca
