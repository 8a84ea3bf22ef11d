// Range checks for numeric options that say what is wrong in words
// ("must be at least 1, got 0") and refuse NaN, which CLI11's own range
// validators let through or report with 300-digit bounds.
#pragma once

#include <CLI/CLI.hpp>

namespace proca {

CLI::Validator AtLeast(double min);             // min <= x
CLI::Validator Above(double min);               // min < x
CLI::Validator Within(double lo, double hi);    // lo <= x <= hi
CLI::Validator AllOrAtLeast(double min);       // -1 (all) or min <= x
CLI::Validator ShardSpec();                     // I/N with 0 <= I < N (query_shard.h)
// A whole number from 0 to 2^64 - 1, for unsigned options: CLI11 would
// read "-1" as 18446744073709551615. RunCli puts it on every one.
CLI::Validator UnsignedInteger();

}  // namespace proca
