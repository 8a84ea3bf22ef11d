// proca merge: the parts of a `localize` or `baseline colmap` run split with
// --shard I/N, joined into the output one run would have written: the
// submission, and for localize the JSONL log (with its settings record, so
// that `localize --out OUT` finds every query done), and OUT.poses.csv;
// each in the order of the whole selection. Refused: parts of different
// runs (command, selection, settings), a part given twice, a missing part,
// a query in two parts, a part whose output lacks one of its queries.
#include <algorithm>
#include <fstream>
#include <map>
#include <memory>
#include <set>

#include <nlohmann/json.hpp>

#include "core/file_identity.h"
#include "core/input_error.h"
#include "core/output_lock.h"
#include "core/text_io.h"
#include "dataset/pose_list_io.h"
#include "pipeline/commands.h"
#include "pipeline/localize_log.h"
#include "pipeline/query_shard.h"
#include "pipeline/path_options.h"

namespace proca {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct MergeOptions {
  std::vector<fs::path> parts;
  fs::path out;
};

// The part records, checked to be the N parts of one run, by index.
std::vector<ShardRecord> ReadParts(const std::vector<fs::path>& parts) {
  std::vector<ShardRecord> records;
  for (const fs::path& p : parts) records.push_back(ReadShardRecord(p));
  const ShardRecord& first = records.front();
  const std::string first_file = ShardRecordPath(parts.front()).string();
  std::map<int, std::size_t> by_index;
  for (std::size_t k = 0; k < records.size(); ++k) {
    const ShardRecord& r = records[k];
    const std::string file = ShardRecordPath(parts[k]).string();
    if (r.command != first.command) {
      throw InputError::InFile(file, "is a part of a " + r.command + " run, " + first_file + " of a " + first.command +
                                         " run");
    }
    if (r.shard.count != first.shard.count) {
      throw InputError::InFile(file, "is part " + r.shard.ToString() + ", " + first_file + " part " +
                                         first.shard.ToString() + ": one run is cut into one number of parts");
    }
    if (r.selection_queries != first.selection_queries || r.selection_fingerprint != first.selection_fingerprint ||
        r.unit != first.unit) {
      throw InputError::InFile(file, "was cut from another selection of queries (" +
                                         std::to_string(r.selection_queries) + ", by " + ShardUnitName(r.unit) +
                                         ") than " + first_file + " (" + std::to_string(first.selection_queries) +
                                         ", by " + ShardUnitName(first.unit) + ")");
    }
    if (const std::string text = SettingsDifferenceText(first.settings, r.settings); !text.empty()) {
      throw InputError::InFile(file, "ran with other settings than " + first_file + ": " + text);
    }
    const auto [at, fresh] = by_index.emplace(r.shard.index, k);
    if (!fresh) {
      throw InputError("overlap: part " + r.shard.ToString() + " is given twice (" + parts[at->second].string() +
                       " and " + parts[k].string() + ")");
    }
  }
  std::string missing;
  for (int i = 0; i < first.shard.count; ++i) {
    if (!by_index.count(i)) missing += (missing.empty() ? "" : ", ") + std::to_string(i);
  }
  if (!missing.empty()) {
    throw InputError("gap: part(s) " + missing + " of " + std::to_string(first.shard.count) +
                     " missing; merge needs every part of the run");
  }
  // One part per place of the selection.
  std::vector<int> owner(first.selection_queries, -1);
  for (std::size_t k = 0; k < records.size(); ++k) {
    for (std::size_t q = 0; q < records[k].positions.size(); ++q) {
      int& part = owner[records[k].positions[q]];
      if (part >= 0) {
        throw InputError("overlap: query " + records[k].queries[q] + " is in " +
                         parts[static_cast<std::size_t>(part)].string() + " and in " + parts[k].string());
      }
      part = static_cast<int>(k);
    }
  }
  const auto none = std::count(owner.begin(), owner.end(), -1);
  if (none > 0) throw InputError("gap: " + std::to_string(none) + " selected queries are in no part");
  return records;
}

// Lines of a text file; a CSV's records, with quoted fields kept whole.
std::vector<std::string> Records(const fs::path& file, bool csv) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError::InFile(file.string(), "cannot read it");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> records;
  std::string current;
  bool quoted = false;
  for (const char c : text) {
    if (c == '"' && csv) quoted = !quoted;
    if (c == '\n' && !quoted) {
      records.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  if (!current.empty()) records.push_back(current);
  return records;
}

// The submission lines of every part, at their queries' places.
void MergeSubmissions(const std::vector<fs::path>& parts, const std::vector<ShardRecord>& records,
                      std::vector<std::string>* lines) {
  for (std::size_t k = 0; k < parts.size(); ++k) {
    ReadSubmission(parts[k]);  // a malformed line is named with its line number
    std::map<std::string, std::size_t> place;
    for (std::size_t q = 0; q < records[k].queries.size(); ++q) {
      place[fs::path(records[k].queries[q]).filename().string()] = records[k].positions[q];
    }
    std::size_t number = 0;
    for (const std::string& line : Records(parts[k], false)) {
      ++number;
      if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
      const std::string name = line.substr(0, line.find_first_of(" \t"));
      const auto it = place.find(name);
      if (it == place.end()) {
        throw InputError::AtLine(parts[k].string(), number, "query " + name + " is not one of this part's queries");
      }
      (*lines)[it->second] = line + "\n";
    }
  }
}

// Where part k wrote its log: as its record says (records from before
// that name none: PART.jsonl).
fs::path PartLog(const fs::path& part, const ShardRecord& record) {
  return record.log.empty() ? fs::path(part.string() + ".jsonl") : record.log;
}

// A part's log must be the one the part finished with (same content, same
// settings): a log replaced or re-run since would merge stale poses.
void CheckPartLog(const fs::path& part, const ShardRecord& record) {
  const fs::path log = PartLog(part, record);
  if (!fs::exists(log)) {
    throw InputError::InFile(log.string(), "missing: the log part " + part.string() + " was written with");
  }
  if (!record.log.empty() && FileFingerprint(log) != record.log_fingerprint) {
    throw InputError::InFile(log.string(), "changed since part " + part.string() +
                                               " was written (its .shard.json records other content); run the "
                                               "part again");
  }
  const json before = json::parse(ReadWholeFile(log.string() + ".settings.json"), nullptr, false);
  json settings = before.is_object() ? before : json();
  if (settings.is_object()) settings.erase("shard");
  if (const std::string text = SettingsDifferenceText(record.settings, settings); !text.empty()) {
    throw InputError::InFile(log.string(), "was written with other settings than part " + part.string() + ": " +
                                               text + "; run the part again");
  }
}

// A part's submission must hold exactly the poses its log gives (a line cut
// or edited would be scored as the run's).
void CheckPartSubmission(const fs::path& part, const ShardRecord& record,
                         const std::map<std::string, json>& log_lines) {
  std::map<std::string, Pose> expected;
  for (const std::string& q : record.queries) {
    const json& j = log_lines.at(q);
    const std::optional<Pose> pose = PoseFromJson(j);
    if (pose && !(record.no_fallback && j.value("status", "") == "fallback")) {
      expected.emplace(fs::path(q).filename().string(), *pose);
    }
  }
  const std::vector<NamedPose> given = ReadSubmission(part);
  for (const NamedPose& p : given) {
    const auto it = expected.find(p.name);
    // Equal up to the last bits a re-normalised quaternion may change.
    const auto near = [](const auto& a, const auto& b) { return (a - b).norm() <= 1e-12 * (1.0 + a.norm()); };
    if (it == expected.end() || !near(it->second.Quaternion().coeffs(), p.pose.Quaternion().coeffs()) ||
        !near(it->second.Translation(), p.pose.Translation())) {
      throw InputError::InFile(part.string(), "the pose of " + p.name + " is not the one its log " +
                                                  PartLog(part, record).string() + " holds; run the part again");
    }
  }
  if (given.size() != expected.size()) {
    throw InputError::InFile(part.string(), "has " + std::to_string(given.size()) + " poses, its log " +
                                                PartLog(part, record).string() + " " +
                                                std::to_string(expected.size()) + "; run the part again");
  }
}

// The log lines of every part at their queries' places (the last line of a
// query, as a resumed run reads them); every query of a part must have one,
// and its submission must agree with them.
void MergeLogs(const std::vector<fs::path>& parts, const std::vector<ShardRecord>& records,
               std::vector<std::string>* lines) {
  for (std::size_t k = 0; k < parts.size(); ++k) {
    CheckPartLog(parts[k], records[k]);
    const fs::path log = PartLog(parts[k], records[k]);
    std::map<std::string, std::string> by_name;
    std::map<std::string, json> parsed;
    std::size_t number = 0;
    for (const std::string& line : Records(log, false)) {
      ++number;
      const json j = json::parse(line, nullptr, false);
      if (j.is_discarded() || !j.is_object() || !j.contains("name") || !j["name"].is_string()) {
        throw InputError::AtLine(log.string(), number, "not a localize log line");
      }
      by_name[j["name"].get<std::string>()] = line + "\n";
      parsed[j["name"].get<std::string>()] = j;
    }
    for (std::size_t q = 0; q < records[k].queries.size(); ++q) {
      const auto it = by_name.find(records[k].queries[q]);
      if (it == by_name.end()) {
        throw InputError::InFile(log.string(), "has no line for query " + records[k].queries[q] +
                                                   ": the part did not finish; run it again");
      }
      (*lines)[records[k].positions[q]] = it->second;
    }
    try {
      CheckPartSubmission(parts[k], records[k], parsed);
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {  // a log line's malformed pose (json)
      throw InputError::InFile(log.string(), e.what());
    }
  }
}

// An existing --out is replaced only by a merge of the same run: a file of
// another run, or an unrelated one, is the user's.
void CheckExistingOutput(const fs::path& out, const ShardRecord& first) {
  const fs::path record = out.string() + ".jsonl.settings.json";
  const bool exists = fs::exists(out) || fs::exists(out.string() + ".jsonl");
  if (!exists) return;
  if (first.command != "localize" || !fs::exists(record)) {
    throw InputError("--out " + out.string() + " exists and is not an earlier merge of this run; remove it or "
                     "choose another output");
  }
  const json before = json::parse(ReadWholeFile(record), nullptr, false);
  std::vector<std::string> diffs;
  SettingsDifferences(before.is_object() ? before : json(), first.settings, "", &diffs);
  if (!diffs.empty()) {
    throw InputError("--out " + out.string() + " holds the merge of another run (" + diffs.front() +
                     "); remove it or choose another output");
  }
}

// OUT.poses.csv: one header, then each part's rows (one per query, in the
// part's order) at their queries' places.
std::string MergePoseTables(const std::vector<fs::path>& parts, const std::vector<ShardRecord>& records) {
  std::string header;
  std::vector<std::string> rows(records.front().selection_queries);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const fs::path table = parts[k].string() + ".poses.csv";
    const std::vector<std::string> r = Records(table, true);
    if (r.size() != records[k].queries.size() + 1) {
      throw InputError::InFile(table.string(), "has " + std::to_string(r.empty() ? 0 : r.size() - 1) + " rows for " +
                                                   std::to_string(records[k].queries.size()) + " queries");
    }
    if (k == 0) header = r[0];
    if (r[0] != header) throw InputError::InFile(table.string(), "has another header than the first part's");
    for (std::size_t q = 0; q < records[k].queries.size(); ++q) rows[records[k].positions[q]] = r[q + 1] + "\n";
  }
  std::string text = header + "\n";
  for (const std::string& row : rows) text += row;
  return text;
}

std::string Joined(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& l : lines) text += l;
  return text;
}

int Run(const MergeOptions& options, const CommandIo& io) {
  const OutputLock lock(LockFileBeside(options.out), "the merged output " + options.out.string());
  const std::vector<ShardRecord> records = ReadParts(options.parts);
  const ShardRecord& first = records.front();
  // The logs the records name are inputs too (RunCli checked only PART.jsonl).
  std::vector<NamedPath> logs;
  for (std::size_t k = 0; k < records.size(); ++k) {
    if (!records[k].log.empty()) logs.push_back({records[k].log, "the log of part " + options.parts[k].string()});
  }
  CheckOutputsAreNotInputs({{options.out, "--out"},
                            {options.out.string() + ".jsonl", "--out (its .jsonl)"},
                            {options.out.string() + ".jsonl.settings.json", "--out (its .jsonl.settings.json)"},
                            {options.out.string() + ".poses.csv", "--out (its .poses.csv)"}},
                           logs);
  CheckExistingOutput(options.out, first);
  std::vector<std::string> submission(first.selection_queries);
  MergeSubmissions(options.parts, records, &submission);
  const std::size_t poses = first.selection_queries -
                            static_cast<std::size_t>(std::count(submission.begin(), submission.end(), std::string()));
  AtomicFileSet files;  // all of the merged output, or none of it
  if (first.command == "localize") {
    std::vector<std::string> log(first.selection_queries);
    MergeLogs(options.parts, records, &log);
    const std::string table = MergePoseTables(options.parts, records);
    // The log and its settings first: a run resumed on OUT then finds them.
    files.Add(options.out.string() + ".jsonl.settings.json", first.settings.dump(1) + "\n");
    files.Add(options.out.string() + ".jsonl", Joined(log));
    files.Add(options.out.string() + ".poses.csv", table);
  }
  files.Add(options.out, Joined(submission));
  files.Commit();
  io.out << "merged " << records.size() << " parts of a " << first.command << " run: " << first.selection_queries
         << " queries, " << poses << " poses to " << options.out.string() << "\n";
  return 0;
}

}  // namespace

void AddMergeCommand(CLI::App& app, CommandAction* run) {
  auto options = std::make_shared<MergeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "merge", "Join the parts of a localize or baseline colmap run split with --shard I/N into one output");
  Reads(cmd->add_option("parts", options->parts, "Each part's --out (all N parts, any order)"),
        {".jsonl", ".jsonl.settings.json", ".poses.csv", ".shard.json"})
      ->required();
  Writes(cmd->add_option("--out", options->out, "Merged submission (and for localize OUT.jsonl, OUT.poses.csv)"),
         {".jsonl", ".jsonl.settings.json", ".poses.csv"})
      ->required();
  cmd->callback([run, options] { *run = [options](const CommandIo& io) { return Run(*options, io); }; });
}

}  // namespace proca
