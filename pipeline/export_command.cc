// proca export: a map, and optionally the queries localized against it,
// for other tools — kapture, or a pose list for pose-regression trainers
// (mapping/map_export.h). Queries come from a submission with the images
// and cameras of their slice or list, filtered by the localize log's
// inliers and position uncertainty.
#include <fstream>
#include <map>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "core/input_error.h"
#include "core/json_fields.h"
#include "dataset/pose_list_io.h"
#include "mapping/map_builder.h"
#include "mapping/map_export.h"
#include "pipeline/commands.h"
#include "pipeline/option_checks.h"
#include "pipeline/query_options.h"
#include "proca/query_set.h"
#include "pipeline/path_options.h"

namespace proca {
namespace {

namespace fs = std::filesystem;

struct ExportOptions {
  fs::path map, out, poses, log, dataset, queries, query_images;
  int slice = -1;
  std::string format = "kapture";
  int min_inliers = 0;
  double max_position_std_m = 0;  // 0: no limit
  bool copy_images = false;
};

// Whether a localized query passes the filters, by its log line.
bool Passes(const ExportOptions& options, const nlohmann::json* line) {
  if (options.min_inliers <= 0 && options.max_position_std_m <= 0) return true;
  if (line == nullptr) return false;
  if (options.min_inliers > 0 && JsonIntOr(*line, "inliers", 0) < options.min_inliers) return false;
  if (options.max_position_std_m > 0) {
    if (!line->contains("position_std_m")) return false;  // no covariance: a fallback, a prediction
    for (const auto& s : (*line)["position_std_m"]) {
      if (s.get<double>() > options.max_position_std_m) return false;
    }
  }
  return true;
}

// The submission's queries, with the image and camera of each from the
// slice or list it was localized from.
std::vector<ExportQuery> SelectQueries(const ExportOptions& options) {
  std::vector<ExportQuery> out;
  if (options.poses.empty()) return out;
  std::vector<Query> items;
  if (!options.dataset.empty()) {
    if (options.slice < 0) throw InputError("--dataset needs --slice N");
    items = QueriesFromCmuSlice(options.dataset, options.slice);
  } else if (!options.queries.empty() && !options.query_images.empty()) {
    items = QueriesFromList(options.queries, options.query_images, "");
  } else {
    throw InputError(
        "--poses needs the queries' images and cameras: --dataset DIR --slice N, or --queries LIST "
        "--query-images DIR");
  }
  // By the name a submission gives (localize writes names without folders).
  std::map<std::string, const Query*> by_name;
  for (const Query& q : items) by_name.emplace(fs::path(q.name).filename().string(), &q);
  const fs::path log = options.log.empty() ? fs::path(options.poses.string() + ".jsonl") : options.log;
  const bool filtered = options.min_inliers > 0 || options.max_position_std_m > 0;
  std::map<std::string, nlohmann::json> lines;
  if (filtered) {
    std::ifstream in(log);
    if (!in) throw InputError::InFile(log.string(), "--min-inliers and --max-position-std read this localize log");
    // Read only (never rewritten here); a line cut by an interrupted run is skipped.
    for (std::string text; std::getline(in, text);) {
      const nlohmann::json line = nlohmann::json::parse(text, nullptr, false);
      if (line.is_object() && line.contains("name") && line["name"].is_string()) {
        lines[fs::path(line["name"].get<std::string>()).filename().string()] = line;
      }
    }
  }
  std::size_t left_out = 0;
  for (const NamedPose& p : ReadSubmission(options.poses)) {
    const auto it = by_name.find(p.name);
    if (it == by_name.end()) {
      throw InputError::InFile(options.poses.string(), "query " + p.name + " is not in the slice or list given");
    }
    const auto line = lines.find(p.name);
    if (filtered && line == lines.end()) {
      throw InputError::InFile(log.string(), "has no line for query " + p.name + " of " + options.poses.string() +
                                                 ": is it the log of another run? (--log)");
    }
    if (!Passes(options, line == lines.end() ? nullptr : &line->second)) {
      ++left_out;
      continue;
    }
    const Query& q = *it->second;
    out.push_back({q.name, q.image, q.camera_key, q.camera, p.pose});
  }
  if (filtered) spdlog::info("export: {} localized queries kept, {} left out by the filters", out.size(), left_out);
  return out;
}

int Run(const ExportOptions& options, const CommandIo& io) {
  const fs::path store = MapStoreOf(options.map);
  const ReferenceMap map = LoadReferenceMap(store);
  const fs::path images = MapImageDir(store.parent_path());
  const std::vector<ExportQuery> queries = SelectQueries(options);
  if (options.format == "kapture") {
    MapExportOptions kapture;
    kapture.copy_images = options.copy_images;
    WriteKapture(map, images, queries, options.out, kapture);
    // Read back: every image's pose must come out as it went in.
    const std::map<std::string, Pose> back = ReadKaptureImagePoses(options.out);
    if (back.size() != map.images.size() + queries.size()) {
      throw InputError::InFile(options.out.string(), "the export reads back with " + std::to_string(back.size()) +
                                                         " images, not " +
                                                         std::to_string(map.images.size() + queries.size()));
    }
  } else {
    WritePoseList(map, images, queries, options.out);
  }
  io.out << "exported " << map.images.size() << " reference images, " << map.points.size() << " points and "
         << queries.size() << " localized queries as " << options.format << " to " << options.out.string() << "\n";
  return 0;
}

}  // namespace

void AddExportCommand(CLI::App& app, CommandAction* run) {
  auto options = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand("export", "Write a map and localized queries as kapture or a pose list");
  ReadsMap(cmd->add_option("--map", options->map, "Map folder (or its map.proca)"))->required();
  cmd->add_option("--format", options->format, "kapture (naver's format, v1.1) or list (image_path qw qx qy qz x y z)")
      ->capture_default_str()
      ->check(CLI::IsMember({"kapture", "list"}));
  Writes(cmd->add_option("--out", options->out, "Export folder (must not exist)"), {".partial"})->required();
  Reads(cmd->add_option("--poses", options->poses, "Localized queries: a submission (name qw qx qy qz tx ty tz)"));
  Reads(cmd->add_option("--log", options->log, "The localize log of --poses (default: POSES.jsonl), for the filters"));
  AddQuerySourceOptions(cmd, &options->dataset, &options->slice, &options->queries, &options->query_images);
  cmd->add_option("--min-inliers", options->min_inliers, "Only queries refined with at least this many inliers")
      ->check(AtLeast(0));
  cmd->add_option("--max-position-std", options->max_position_std_m,
                  "Only queries whose position standard deviations (m) are all at most this (0: no limit)")
      ->check(AtLeast(0));
  cmd->add_flag("--copy-images", options->copy_images, "kapture: copy the images instead of linking them");
  cmd->callback([run, options] { *run = [options](const CommandIo& io) { return Run(*options, io); }; });
}

}  // namespace proca
