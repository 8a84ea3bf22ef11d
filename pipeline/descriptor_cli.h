// The command-line options of a retrieval descriptor, shared by `proca
// index` and `proca recall`.
#pragma once

#include <CLI/CLI.hpp>

#include "retrieval/global_descriptor.h"
#include "retrieval/place_index.h"

namespace proca {

void AddDescriptorOptions(CLI::App* cmd, DescriptorOptions* options);
// --index-type and its parameters.
void AddIndexTypeOptions(CLI::App* cmd, PlaceIndexOptions* options);

}  // namespace proca
