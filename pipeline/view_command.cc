// proca view: a map and its localized queries in 3D, as a page that opens
// offline from its folder.
#include "pipeline/view.h"

#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "core/input_error.h"
#include "core/text_io.h"
#include "dataset/cmu_dataset.h"
#include "dataset/pose_list_io.h"
#include "mapping/map_builder.h"
#include "pipeline/commands.h"
#include "pipeline/option_checks.h"
#include "pipeline/path_options.h"

namespace proca {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

struct LoggedQuery {
  std::string status;
  int inliers = -1;
  std::string reference;
};

// Per query of a localize log, its last line's status, inliers and
// top-ranked candidate. Throws InputError "LOG:LINE: ..." for a line that
// is not a log record.
std::map<std::string, LoggedQuery> ReadLog(const fs::path& log) {
  std::map<std::string, LoggedQuery> out;
  std::istringstream in(ReadWholeFile(log));
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (line.empty()) continue;
    const json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("name") || !j["name"].is_string()) {
      throw InputError::AtLine(log.string(), n, "not a localize log line");
    }
    LoggedQuery q;
    if (j.contains("status") && j["status"].is_string()) q.status = j["status"].get<std::string>();
    if (j.contains("inliers") && j["inliers"].is_number_integer()) q.inliers = j["inliers"].get<int>();
    if (j.contains("candidates") && j["candidates"].is_array() && !j["candidates"].empty() &&
        j["candidates"][0].is_string()) {
      q.reference = j["candidates"][0].get<std::string>();
    }
    out[j["name"].get<std::string>()] = q;
  }
  return out;
}

}  // namespace

MapViewCounts WriteView(const ViewOptions& options) {
  std::optional<CmuDataset> ds;
  if (!options.dataset.empty()) ds = CmuDataset::Open(options.dataset);
  std::vector<std::unique_ptr<ReferenceMap>> maps;
  std::vector<ViewMap> view_maps;
  std::vector<ViewQueryGroup> groups;
  for (const ViewSlice& s : options.slices) {
    maps.push_back(std::make_unique<ReferenceMap>(LoadReferenceMap(MapStoreOf(s.map))));
    const std::string label = s.slice >= 0 ? "slice " + std::to_string(s.slice) : s.map.filename().string();
    view_maps.push_back({label, maps.back().get()});
    std::map<std::string, Pose> truth;
    const CmuSlice* slice = nullptr;
    if (ds && s.slice >= 0) {
      slice = &ds->Slice(s.slice);
      for (const NamedPose& p : ds->QueryPoses(s.slice)) truth.emplace(p.name, p.pose);
    }
    for (const ViewRun& run : s.runs) {
      const fs::path log = run.poses.string() + ".jsonl";
      const std::map<std::string, LoggedQuery> logged =
          fs::is_regular_file(log) ? ReadLog(log) : std::map<std::string, LoggedQuery>{};
      ViewQueryGroup g{run.label, label, {}};
      for (const NamedPose& p : ReadSubmission(run.poses)) {
        ViewQuery q;
        q.name = p.name;
        q.estimate = p.pose;
        if (const auto t = truth.find(p.name); t != truth.end()) q.truth = t->second;
        if (const auto l = logged.find(p.name); l != logged.end()) {
          q.status = l->second.status;
          q.inliers = l->second.inliers;
          q.reference = l->second.reference;
        }
        if (slice != nullptr) {
          q.camera = ds->CameraOfImage(p.name);
          q.image = slice->QueryDir() / p.name;
          if (!q.reference.empty()) q.reference_image = slice->DatabaseDir() / q.reference;
        }
        g.queries.push_back(std::move(q));
      }
      groups.push_back(std::move(g));
    }
  }
  return WriteMapView(options.out, view_maps, groups, options.view);
}

void AddViewCommand(CLI::App& app, CommandAction* run) {
  auto options = std::make_shared<ViewOptions>();
  auto map = std::make_shared<fs::path>();
  auto slice = std::make_shared<int>(-1);
  auto poses = std::make_shared<std::vector<fs::path>>();
  auto labels = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = app.add_subcommand(
      "view", "A map and its localized queries in 3D: an HTML page (three.js) that opens offline from --out");
  ReadsMap(cmd->add_option("--map", *map, "Map folder (or its map.proca)"))->required();
  Reads(cmd->add_option("--poses", *poses, "Localized queries: a submission (its POSES.jsonl log is read when there); repeatable"),
        {".jsonl"});
  cmd->add_option("--label", *labels, "The method's name for each --poses, in order (default: the file's name)");
  Reads(cmd->add_option("--dataset", options->dataset,
                        "CMU-Seasons layout: the queries' ground truth, cameras and images (with --slice)"));
  cmd->add_option("--slice", *slice, "The map's slice of --dataset")->check(AtLeast(0));
  cmd->add_option("--max-points", options->view.max_points,
                  "Map points drawn; above it the map is voxel-subsampled to it")
      ->capture_default_str()
      ->check(AtLeast(1));
  Writes(cmd->add_option("--out", options->out, "Folder for index.html and its files (an earlier view there is replaced)"),
         {".partial"})
      ->required();
  cmd->callback([run, options, map, slice, poses, labels] {
    *run = [options, map, slice, poses, labels](const CommandIo& io) {
      if (labels->size() > poses->size()) throw InputError("view: more --label than --poses");
      if (!options->dataset.empty() && *slice < 0) throw InputError("view: --dataset needs --slice (the map's slice)");
      if (options->dataset.empty() && *slice >= 0) throw InputError("view: --slice needs --dataset");
      ViewSlice s{*map, *slice, {}};
      for (std::size_t i = 0; i < poses->size(); ++i) {
        s.runs.push_back({i < labels->size() ? (*labels)[i] : (*poses)[i].filename().string(), (*poses)[i]});
      }
      options->slices = {s};
      const MapViewCounts c = WriteView(*options);
      spdlog::info("view: {} points, {} reference cameras, {} queries", c.points, c.cameras, c.queries);
      io.out << (options->out / "index.html").string() << '\n';
      return 0;
    };
  });
}

}  // namespace proca
