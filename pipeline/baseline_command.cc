// proca baseline colmap: the COLMAP peer's poses in the submission format,
// so that `proca eval` shows it next to proca.
#include <memory>

#include <nlohmann/json.hpp>

#include "core/input_error.h"
#include "core/text_io.h"
#include "dataset/pose_list_io.h"
#include "eval/colmap_registration.h"
#include "pipeline/commands.h"
#include "pipeline/option_checks.h"
#include "pipeline/query_options.h"
#include "pipeline/query_shard.h"
#include "pipeline/query_subset.h"
#include "pipeline/path_options.h"

namespace proca {
namespace {

namespace fs = std::filesystem;

struct BaselineOptions {
  fs::path map, dataset, queries, query_images, out, work, report;
  int slice = -1;
  std::size_t limit = 0;
  int query_stride = 1;
  QueryShard shard;
  ColmapRegistrationOptions colmap;
};

int Run(const BaselineOptions& options, const CommandIo& io) {
  std::vector<Query> items = ReadQuerySource(options.dataset, options.slice, options.queries, options.query_images);
  const fs::path image_dir = options.dataset.empty() ? options.query_images : items.front().image.parent_path();
  KeepEveryNth(items, options.query_stride);
  if (options.limit > 0 && items.size() > options.limit) {
    items.erase(items.begin() + static_cast<std::ptrdiff_t>(options.limit), items.end());
  }
  // --shard: single queries dealt out by name (query_shard.h); each part
  // builds its own vocabulary tree.
  const std::vector<std::string> names = NamesOf(items);
  std::vector<std::size_t> positions;
  if (!options.shard.IsWhole()) {
    positions = ShardPositions(names, {}, ShardUnit::kQuery, 0, options.shard);
    std::vector<Query> kept = ItemsAt(items, positions);
    io.err << "baseline colmap: shard " << options.shard.ToString() << ": " << kept.size() << " of the "
           << items.size() << " selected queries\n";
    items = std::move(kept);
  }
  std::vector<ColmapQuery> queries;
  for (const Query& q : items) queries.push_back({q.name, q.camera});
  ColmapRegistrationOptions co = options.colmap;
  // The submission, a part's record and the report: all or none.
  AtomicFileSet files;
  const auto record_part = [&] {
    if (options.shard.IsWhole()) return;
    const nlohmann::json settings = {{"map", std::to_string(FolderFingerprint(options.map))},
                                     {"visual_words", co.visual_words},
                                     {"vocabulary_images", co.vocabulary_images},
                                     {"retrieved_images", co.retrieved_images}};
    files.Add(ShardRecordPath(options.out),
              ShardRecordText(MakeShardRecord("baseline colmap", options.shard, ShardUnit::kQuery, names, positions,
                                              settings)));
  };
  if (queries.empty()) {  // a part with no queries (more parts than queries)
    files.Add(options.out, SubmissionText(options.out, {}));
    record_part();
    files.Commit();
    io.out << "wrote 0 poses to " << options.out.string() << '\n';
    return 0;
  }
  co.work = options.work.empty() ? fs::path(options.out.string() + ".colmap") : options.work;
  const ColmapRegistrationResult r = RegisterWithColmap(
      options.map, image_dir, queries, co, [&](const std::string& s) { io.err << "baseline colmap: " << s << "\n"; });
  files.Add(options.out, SubmissionText(options.out, r.poses));
  record_part();
  nlohmann::json steps;
  for (const auto& [name, s] : r.step_seconds) steps[name] = s;
  const double per_query = r.query_seconds / static_cast<double>(queries.size());
  const nlohmann::json report = {{"queries", queries.size()},
                                 {"registered", r.poses.size()},
                                 {"vocabulary_seconds", r.vocabulary_seconds},
                                 {"query_seconds", r.query_seconds},
                                 {"seconds_per_query", per_query},
                                 {"steps", steps}};
  if (!options.report.empty()) files.Add(options.report, report.dump(2) + "\n");
  files.Commit();
  char line[200];
  std::snprintf(line, sizeof line, "baseline colmap: %zu of %zu queries registered; %.0f ms per query (tree %.1f s)\n",
                r.poses.size(), queries.size(), 1000 * per_query, r.vocabulary_seconds);
  io.err << line;
  io.out << "wrote " << r.poses.size() << " poses to " << options.out.string() << '\n';
  return 0;
}

}  // namespace

void AddBaselineCommand(CLI::App& app, CommandAction* run) {
  auto options = std::make_shared<BaselineOptions>();
  CLI::App* base = app.add_subcommand("baseline", "Run a peer method for comparison");
  base->require_subcommand(1);
  CLI::App* cmd = base->add_subcommand(
      "colmap", "COLMAP's own way: vocabulary tree from the map, vocab_tree_matcher, image_registrator");
  ReadsMap(cmd->add_option("--map", options->map, "Map folder built by proca map from known poses"))->required();
  AddQuerySourceOptions(cmd, &options->dataset, &options->slice, &options->queries, &options->query_images);
  Writes(cmd->add_option("--out", options->out, "Submission file of the registered queries"), {".colmap", ".shard.json"})->required();
  Writes(cmd->add_option("--work", options->work, "Working folder (default OUT.colmap)"));
  Writes(cmd->add_option("--report", options->report, "JSON report: registered count, per-step and per-query seconds"));
  AddQuerySelectionOptions(cmd, &options->limit, &options->query_stride, &options->shard, "by name");
  cmd->add_option("--visual-words", options->colmap.visual_words, "Vocabulary tree size")->check(AtLeast(256))->capture_default_str();
  cmd->add_option("--vocabulary-images", options->colmap.vocabulary_images,
                  "Reference images the tree's k-means is trained on (-1: all; fewer is faster)")
      ->capture_default_str()
      ->check(AllOrAtLeast(1));
  cmd->add_option("--retrieved-images", options->colmap.retrieved_images, "Reference images matched per query")->check(AtLeast(1))
      ->capture_default_str();
  cmd->add_option("--threads", options->colmap.threads, "COLMAP threads")->capture_default_str()->check(AtLeast(1));
  cmd->callback([run, options] { *run = [options](const CommandIo& io) { return Run(*options, io); }; });
}

}  // namespace proca
