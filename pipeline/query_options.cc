#include "pipeline/query_options.h"

#include "core/input_error.h"
#include "pipeline/option_checks.h"
#include "pipeline/path_options.h"
#include "proca/query_set.h"

namespace proca {

void AddQuerySourceOptions(CLI::App* cmd, std::filesystem::path* dataset, int* slice, std::filesystem::path* queries,
                           std::filesystem::path* query_images) {
  Reads(cmd->add_option("--dataset", *dataset, "CMU-Seasons layout the queries come from (with --slice)"));
  cmd->add_option("--slice", *slice, "Slice number in the dataset");
  Reads(cmd->add_option("--queries", *queries, "Query list, 'name MODEL W H params' per line (hloc style)"));
  Reads(cmd->add_option("--query-images", *query_images, "Folder the query list's names are relative to"));
}

std::vector<Query> ReadQuerySource(const std::filesystem::path& dataset, int slice,
                                   const std::filesystem::path& queries, const std::filesystem::path& query_images,
                                   const std::filesystem::path& truth) {
  if (!dataset.empty()) {
    if (slice < 0) throw InputError("--dataset needs --slice N");
    return QueriesFromCmuSlice(dataset, slice);
  }
  if (!queries.empty()) {
    if (query_images.empty()) throw InputError("--queries needs --query-images DIR");
    return QueriesFromList(queries, query_images, truth);
  }
  throw InputError("give --dataset DIR --slice N, or --queries LIST --query-images DIR");
}

void AddQuerySelectionOptions(CLI::App* cmd, std::size_t* limit, int* query_stride, QueryShard* shard,
                              const std::string& shard_unit) {
  cmd->add_option("--limit", *limit, "Only the first N queries");
  cmd->add_option("--query-stride", *query_stride, "Only every Nth query name (sorted); eval takes the same option")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_option_function<std::string>(
         "--shard", [shard](const std::string& text) { *shard = ParseQueryShard(text); },
         "Only the I-th of N disjoint parts of the selected queries (I/N, from 0; " + shard_unit +
             "); proca merge joins the parts")
      ->check(ShardSpec());
}

}  // namespace proca
