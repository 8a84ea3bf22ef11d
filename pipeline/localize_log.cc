#include "pipeline/localize_log.h"

#include <fstream>

#include <nlohmann/json.hpp>

#include "core/input_error.h"

namespace proca {

std::vector<LoggedRetrieval> ReadLoggedRetrievals(const std::filesystem::path& log) {
  std::ifstream in(log);
  if (!in) throw InputError::InFile(log.string(), "cannot read the localize log");
  std::vector<LoggedRetrieval> out;
  std::size_t line_number = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.contains("name") || !j["name"].is_string()) {
      throw InputError::AtLine(log.string(), line_number, "not a localize log line");
    }
    LoggedRetrieval r{j["name"].get<std::string>(), "", line_number};
    if (j.contains("candidates") && j["candidates"].is_array() && !j["candidates"].empty()) {
      r.top_candidate = j["candidates"][0].get<std::string>();
    }
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace proca
