// The options of the tiny synthetic benchmark as the tests render it: the
// preset, a seed and an output folder; a test sets anything else itself.
#pragma once

#include <cstdint>
#include <filesystem>

#include "dataset/synth/synth.h"

namespace proca::testing {

inline SynthOptions TinyBenchmark(const std::filesystem::path& out, std::uint64_t seed) {
  SynthOptions options;
  options.preset = "tiny";
  options.seed = seed;
  options.out = out;
  return options;
}

}  // namespace proca::testing
