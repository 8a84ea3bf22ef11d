// proca pairs: a retrieval index's top-k references for each query, as
// hloc's pairs file, and optionally every query's and reference's global
// code as hloc's HDF5 global descriptors, so that proca's retrieval feeds
// hloc's matchers (and hloc's files feed `localize --retrieval pairs`).
#include <memory>

#include <spdlog/spdlog.h>

#include "core/input_error.h"
#include "core/output_lock.h"
#include "core/text_io.h"
#include "dataset/retrieval_pairs_io.h"
#include "mapping/map_builder.h"
#include "pipeline/commands.h"
#include "pipeline/descriptor_cli.h"
#include "pipeline/option_checks.h"
#include "pipeline/path_options.h"
#include "pipeline/progress_bar.h"
#include "pipeline/query_options.h"
#include "proca/localizer.h"
#include "retrieval/hloc_descriptors_io.h"

namespace proca {
namespace {

namespace fs = std::filesystem;

struct PairsOptions {
  fs::path map, index, dataset, queries, query_images, out, descriptors;
  int slice = -1;
  int top_k = 20;
  bool same_camera = false;
  ShiftRerankOptions rerank;
  std::string query_prefix, reference_prefix;
};

int Run(const PairsOptions& options, const CommandIo& io) {
  // One run per output: two would share its temporaries.
  const OutputLock lock(LockFileBeside(options.out), "the pairs " + options.out.string());
  const std::vector<Query> queries =
      ReadQuerySource(options.dataset, options.slice, options.queries, options.query_images);
  if (options.same_camera && options.dataset.empty()) {
    throw InputError("--same-camera needs CMU camera ids from --dataset names; a query list has none");
  }
  const ReferenceMap map = ReferenceMap::Load(options.map);
  Retriever retriever = Retriever::Load(options.index);
  if (options.rerank.k > 0 && retriever.CanRerank()) retriever.SetReferenceImages(MapImageDir(options.map));
  LocalizerConfig config;
  config.retrieval = CandidateRetrieval::kIndex;
  config.top_k = options.top_k;
  config.same_camera = options.same_camera;
  config.rerank = options.rerank;
  const Localizer localizer(map, &retriever, config);
  spdlog::info("pairs: the top {} of {} ({}) for {} queries", options.top_k, options.index.string(), retriever.Method(),
               queries.size());

  std::vector<RetrievalPair> pairs;
  std::vector<NamedDescriptor> codes;
  ProgressBar bar(io.err, "pairs", "queries", io.interactive);
  for (std::size_t i = 0; i < queries.size(); ++i) {
    std::vector<float> code;
    for (const Candidate& c : localizer.Retrieve(queries[i], &code)) {
      pairs.push_back({options.query_prefix + queries[i].name, options.reference_prefix + map.images[c.image].name});
    }
    if (!options.descriptors.empty()) codes.push_back({options.query_prefix + queries[i].name, std::move(code)});
    bar.Update(i + 1, queries.size());
  }
  bar.Finish();
  // Both files or neither.
  AtomicFileSet files;
  files.Add(options.out, RetrievalPairsText(pairs));
  if (!options.descriptors.empty()) {
    for (std::size_t r = 0; r < retriever.ReferenceNames().size(); ++r) {
      codes.push_back({options.reference_prefix + retriever.ReferenceNames()[r], retriever.ReferenceCodes()[r]});
    }
    files.Add(options.descriptors, HlocGlobalDescriptorsFile(options.descriptors, codes));
  }
  files.Commit();
  if (!options.descriptors.empty()) {
    io.out << "wrote " << codes.size() << " global descriptors to " << options.descriptors.string() << '\n';
  }
  io.out << "wrote " << pairs.size() << " pairs to " << options.out.string() << '\n';
  return 0;
}

}  // namespace

void AddPairsCommand(CLI::App& app, CommandAction* run) {
  auto options = std::make_shared<PairsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "pairs", "A retrieval index's top-k references per query as hloc's pairs file (and global descriptors as HDF5)");
  ReadsMap(cmd->add_option("--map", options->map, "Map folder (from proca map)"))->required();
  Reads(cmd->add_option("--index", options->index, "Retrieval index (from proca index)"))->required();
  AddQuerySourceOptions(cmd, &options->dataset, &options->slice, &options->queries, &options->query_images);
  cmd->add_option("--top-k", options->top_k, "References per query")->capture_default_str()->check(AtLeast(1));
  cmd->add_flag("--same-camera", options->same_camera, "Only reference images of the query's camera");
  AddRerankOptions(cmd, &options->rerank);
  cmd->add_option("--query-prefix", options->query_prefix,
                  "Written before each query's name (hloc's names are relative to its image folder, e.g. query/)");
  cmd->add_option("--reference-prefix", options->reference_prefix,
                  "Written before each reference's name (e.g. db/)");
  Writes(cmd->add_option("--descriptors", options->descriptors,
                         "Also every query's and reference's global code, as hloc's HDF5 global descriptors"));
  Writes(cmd->add_option("--out", options->out, "Pairs file: 'query_name reference_name' per line, best first"))
      ->required();
  cmd->callback([run, options] { *run = [options](const CommandIo& io) { return Run(*options, io); }; });
}

}  // namespace proca
