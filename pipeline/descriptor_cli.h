// The command-line options of a retrieval descriptor, shared by `proca
// index` and `proca recall`.
#pragma once

#include <CLI/CLI.hpp>

#include "retrieval/global_descriptor.h"

namespace proca {

void AddDescriptorOptions(CLI::App* cmd, DescriptorOptions* o);

}  // namespace proca
