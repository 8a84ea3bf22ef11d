// Reading back what `proca localize` logged: per query, its name and its
// top-ranked candidate (the copy protocol's answer and the figures' pair).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace proca {

struct LoggedRetrieval {
  std::string query;
  std::string top_candidate;  // empty when the query got no candidates
  std::size_t line = 0;       // in the log, for error messages
};

// Throws InputError "LOG:LINE: ..." for a line that is not a localize record.
std::vector<LoggedRetrieval> ReadLoggedRetrievals(const std::filesystem::path& log);

}  // namespace proca
