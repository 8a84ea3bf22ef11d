#include "pipeline/path_options.h"

#include <system_error>

#include "core/output_lock.h"
#include "mapping/map_builder.h"

namespace proca {
namespace {

namespace fs = std::filesystem;

thread_local PathOptionScope* current_scope = nullptr;

CLI::Option* Declare(CLI::Option* option, bool output, bool writes_value, PathExpansion expand,
                     std::vector<std::string> suffixes) {
  if (PathOptionScope* scope = PathOptionScope::Current()) {
    scope->Add({option, output, writes_value, std::move(expand), std::move(suffixes)});
  }
  return option;
}

std::string OptionName(const CLI::Option* option) {
  const std::string name = option->get_name();
  return name.rfind("-", 0) == 0 ? name : "the " + name;  // a positional: "the parts"
}

}  // namespace

CLI::Option* Reads(CLI::Option* option, std::vector<std::string> suffixes) {
  return Declare(option, false, false, [suffixes](const fs::path& value, const std::string& name) {
    std::vector<NamedPath> paths = {{value, name}};
    for (const std::string& suffix : suffixes) paths.push_back({value.string() + suffix, name + " (its " + suffix + ")"});
    return paths;
  }, {});
}

CLI::Option* ReadsMap(CLI::Option* option) {
  return Declare(option, false, false, [](const fs::path& value, const std::string& name) {
    std::vector<NamedPath> paths = {{MapStoreOf(value), name + "'s map store"}};
    std::error_code ec;
    if (fs::is_directory(value, ec)) {
      try {
        paths.push_back({MapImageDir(value), name + "'s reference images"});
      } catch (const std::exception&) {
        // A map that does not record them: nothing more to protect.
      }
    }
    return paths;
  }, {});
}

CLI::Option* Writes(CLI::Option* option, std::vector<std::string> suffixes) {
  suffixes.push_back(".lock");
  return Declare(option, true, true, nullptr, std::move(suffixes));
}

CLI::Option* WritesBeside(CLI::Option* option, std::vector<std::string> suffixes) {
  suffixes.push_back(".lock");
  return Declare(option, true, false, nullptr, std::move(suffixes));
}

PathOptionScope::PathOptionScope() : outer_(current_scope) { current_scope = this; }
PathOptionScope::~PathOptionScope() { current_scope = outer_; }
PathOptionScope* PathOptionScope::Current() { return current_scope; }

bool PathOptionScope::Declared(const CLI::Option* option) const {
  for (const Entry& e : entries_) {
    if (e.option == option) return true;
  }
  return false;
}

void PathOptionScope::Check() const {
  std::vector<NamedPath> inputs, outputs, values;
  for (const Entry& e : entries_) {
    if (e.option->count() == 0) continue;
    const std::string name = OptionName(e.option);
    for (const std::string& value : e.option->results()) {
      if (value.empty()) continue;
      if (!e.output) {
        for (NamedPath& p : e.expand(value, name)) inputs.push_back(std::move(p));
        continue;
      }
      if (e.writes_value) {
        outputs.push_back({value, name});
        values.push_back({value, name});
      }
      // OUT.lock beside "idx/" is idx.lock: trailing separators dropped.
      const fs::path bare = WithoutTrailingSeparators(value);
      for (const std::string& suffix : e.suffixes) {
        outputs.push_back({bare.string() + suffix, name + " (its " + suffix + ")"});
      }
    }
  }
  CheckOutputsAreNotInputs(outputs, inputs);
  // The options' own values only: OUT's derived files (OUT.jsonl) may be
  // named by an option of their own (--log OUT.jsonl).
  CheckOutputsDiffer(values);
}

}  // namespace proca
