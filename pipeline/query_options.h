// The options by which `localize`, `baseline colmap` and `export` take their
// queries, declared once so the three commands spell and explain them alike:
// where the queries come from (a CMU-Seasons slice or an hloc-style list)
// and which of them a run takes.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "pipeline/query_shard.h"
#include "proca/localizer.h"

namespace proca {

// --dataset, --slice, --queries, --query-images.
void AddQuerySourceOptions(CLI::App* cmd, std::filesystem::path* dataset, int* slice, std::filesystem::path* queries,
                           std::filesystem::path* query_images);

// The queries those options name: a CMU-Seasons slice's, or a list's with
// its image folder (and `truth`, optional, its ground-truth poses). Throws
// InputError for an incomplete or missing source.
std::vector<Query> ReadQuerySource(const std::filesystem::path& dataset, int slice,
                                   const std::filesystem::path& queries, const std::filesystem::path& query_images,
                                   const std::filesystem::path& truth = {});

// --limit, --query-stride (query_subset.h) and --shard (query_shard.h);
// `shard_unit` says what a part keeps whole ("by name", "whole frames with
// --rig, ...").
void AddQuerySelectionOptions(CLI::App* cmd, std::size_t* limit, int* query_stride, QueryShard* shard,
                              const std::string& shard_unit);

}  // namespace proca
