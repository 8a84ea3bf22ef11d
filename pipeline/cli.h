// The `proca` command line. main() is a thin wrapper so that tests can run
// the whole command line in-process and read what it prints.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace proca {

// Exit codes of the `proca` executable.
enum ExitCode : int {
  kExitOk = 0,
  kExitError = 1,        // bad input or a failed stage; one line on stderr
  kExitUsage = 2,        // unknown command or option
};

// args[0] is the program name. Normal output goes to `out`, errors and
// diagnostics to `err`.
int RunCli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace proca
