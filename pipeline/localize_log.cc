#include "pipeline/localize_log.h"

#include <cmath>
#include <fstream>
#include <set>

#include "core/input_error.h"
#include "core/text_io.h"

namespace proca {

namespace fs = std::filesystem;
using nlohmann::json;

void SettingsDifferences(const json& before, const json& now, const std::string& prefix, std::vector<std::string>* out) {
  std::set<std::string> keys;
  for (const auto& [k, v] : before.items()) keys.insert(k);
  for (const auto& [k, v] : now.items()) keys.insert(k);
  for (const std::string& k : keys) {
    const json a = before.contains(k) ? before.at(k) : json("none");
    const json b = now.contains(k) ? now.at(k) : json("none");
    if (a.is_object() && b.is_object()) {
      SettingsDifferences(a, b, prefix + k + ".", out);
    } else if (a != b) {
      out->push_back(prefix + k + " " + a.dump() + " (now " + b.dump() + ")");
    }
  }
}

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

namespace {

// The n finite numbers of `j[key]`, or false. (A const json's operator[]
// does not check an array's bounds: a short array read blindly is a heap
// overflow, as fuzzing the resumed log found.)
bool FiniteNumbers(const json& j, const char* key, std::size_t n, double* out) {
  if (!j.is_object() || !j.contains(key)) return false;
  const json& a = j.at(key);
  if (!a.is_array() || a.size() != n) return false;
  for (std::size_t i = 0; i < n; ++i) {
    if (!a.at(i).is_number()) return false;
    out[i] = a.at(i).get<double>();
    if (!std::isfinite(out[i])) return false;
  }
  return true;
}

}  // namespace

std::optional<Pose> PoseFromJson(const json& j) {
  if (!j.is_object() || !j.contains("pose")) return std::nullopt;
  const json& p = j.at("pose");
  double q[4], t[3];
  if (!FiniteNumbers(p, "q", 4, q) || !FiniteNumbers(p, "t", 3, t) ||
      !(std::abs(q[0]) + std::abs(q[1]) + std::abs(q[2]) + std::abs(q[3]) > 0)) {
    throw InputError("a localize log line's pose is not {\"q\": [w, x, y, z], \"t\": [x, y, z]}: " + p.dump());
  }
  return Pose(Eigen::Quaterniond(q[0], q[1], q[2], q[3]), Eigen::Vector3d(t[0], t[1], t[2]));
}

std::string SettingsDifferenceText(const json& before, const json& now) {
  std::vector<std::string> diffs;
  SettingsDifferences(before, now, "", &diffs);
  std::string text;
  for (const std::string& d : diffs) text += (text.empty() ? "" : ", ") + d;
  return text;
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
    if (const std::string text = SettingsDifferenceText(before, settings); !text.empty()) {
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
    // A line cut by an interruption, or one that is not a whole record, is
    // localized again rather than trusted.
    bool whole = !j.is_discarded() && j.is_object() && j.contains("name") && j.at("name").is_string() &&
                 j.contains("status") && j.at("status").is_string();
    if (whole) {
      try {
        PoseFromJson(j);
      } catch (const InputError&) {
        whole = false;
      }
    }
    if (!whole) {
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
