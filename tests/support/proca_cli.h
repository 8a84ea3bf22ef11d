// `proca ARGS...` run in-process through RunCli, as the command line runs
// it: the exit code and what it printed.
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include "pipeline/cli.h"

namespace proca::testing {

struct CliRun {
  int code;
  std::string out;
  std::string err;
};

inline CliRun Proca(std::vector<std::string> args) {
  args.insert(args.begin(), "proca");
  std::ostringstream out, err;
  const int code = RunCli(args, out, err);
  return {code, out.str(), err.str()};
}

}  // namespace proca::testing
