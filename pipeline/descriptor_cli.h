// The command-line options of a retrieval descriptor, shared by `proca
// index` and `proca recall`, and of re-ranking (`recall`, `localize`).
#pragma once

#include <CLI/CLI.hpp>

#include "retrieval/global_descriptor.h"
#include "retrieval/place_index.h"
#include "retrieval/view_shift.h"

namespace proca {

void AddDescriptorOptions(CLI::App* cmd, DescriptorOptions* options);
// --index-type and its parameters.
void AddIndexTypeOptions(CLI::App* cmd, PlaceIndexOptions* options);
// --rerank K and --rerank-radius M.
void AddRerankOptions(CLI::App* cmd, ShiftRerankOptions* options);

}  // namespace proca
