#include "pipeline/localize_log.h"

#include <fstream>
#include <set>

#include "core/input_error.h"
#include "core/text_io.h"

namespace proca {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// "key before (now after)" for every leaf that differs, dotted paths.
void Differences(const json& before, const json& now, const std::string& prefix, std::vector<std::string>* out) {
  std::set<std::string> keys;
  for (const auto& [k, v] : before.items()) keys.insert(k);
  for (const auto& [k, v] : now.items()) keys.insert(k);
  for (const std::string& k : keys) {
    const json a = before.contains(k) ? before.at(k) : json("none");
    const json b = now.contains(k) ? now.at(k) : json("none");
    if (a.is_object() && b.is_object()) {
      Differences(a, b, prefix + k + ".", out);
    } else if (a != b) {
      out->push_back(prefix + k + " " + a.dump() + " (now " + b.dump() + ")");
    }
  }
}

}  // namespace

std::vector<LoggedRetrieval> ReadLoggedRetrievals(const std::filesystem::path& log) {
  std::ifstream in(log);
  if (!in) throw InputError::InFile(log.string(), "cannot read the localize log");
  std::vector<LoggedRetrieval> out;
  std::size_t line_number = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.contains("name") || !j["name"].is_string()) {
      throw InputError::AtLine(log.string(), line_number, "not a localize log line");
    }
    LoggedRetrieval r{j["name"].get<std::string>(), {}, line_number};
    if (j.contains("candidates") && j["candidates"].is_array()) {
      for (const json& c : j["candidates"]) {
        if (!c.is_string()) throw InputError::AtLine(log.string(), line_number, "a candidate that is not a name");
        r.candidates.push_back(c.get<std::string>());
      }
    }
    out.push_back(std::move(r));
  }
  return out;
}

json PoseJson(const Pose& p) {
  const Eigen::Quaterniond& q = p.Quaternion();
  return {{"q", {q.w(), q.x(), q.y(), q.z()}}, {"t", {p.Translation().x(), p.Translation().y(), p.Translation().z()}}};
}

std::optional<Pose> PoseFromJson(const json& j) {
  if (!j.contains("pose")) return std::nullopt;
  const json& p = j["pose"];
  const Eigen::Quaterniond q(p["q"][0].get<double>(), p["q"][1].get<double>(), p["q"][2].get<double>(),
                             p["q"][3].get<double>());
  return Pose(q, Eigen::Vector3d(p["t"][0].get<double>(), p["t"][1].get<double>(), p["t"][2].get<double>()));
}

void CheckResumeSettings(const fs::path& log, bool resuming, const json& settings) {
  const fs::path record = log.string() + ".settings.json";
  if (resuming) {
    std::ifstream in(record);
    const json before = in ? json::parse(in, nullptr, false) : json();
    if (!before.is_object()) {
      throw InputError::InFile(log.string(), "has no readable settings record (" + record.filename().string() +
                                                 "), so resuming it could mix two runs; give another --log (or "
                                                 "delete it)");
    }
    std::vector<std::string> diffs;
    Differences(before, settings, "", &diffs);
    if (!diffs.empty()) {
      std::string text;
      for (const std::string& d : diffs) text += (text.empty() ? "" : ", ") + d;
      throw InputError::InFile(log.string(), "was written by a run with other settings: " + text +
                                                 "; give another --log (or delete it)");
    }
  }
  WriteFileAtomically(record, settings.dump(1) + "\n");
}

std::map<std::string, json> ResumeLog(const fs::path& log) {
  std::map<std::string, json> done;
  std::ifstream in(log);
  if (!in) return done;
  std::string kept;
  bool dropped = false;
  for (std::string line; std::getline(in, line);) {
    json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.contains("name") || !j.contains("status")) {
      dropped = true;
      continue;
    }
    done[j["name"].get<std::string>()] = j;
    kept += line + "\n";
  }
  in.close();
  if (dropped) WriteFileAtomically(log, kept);
  return done;
}

}  // namespace proca
