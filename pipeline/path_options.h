// Which of a command's options name what it reads and what it writes,
// declared where each option is added. RunCli checks, before any command
// starts, that no output (nor a file named after it: OUT.jsonl, OUT.lock…)
// is, lies inside or holds an input (core/file_identity.h), so the rule
// holds for every command and every option without a check of its own.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/file_identity.h"

namespace proca {

// The paths an input option's value stands for, each named for messages:
// itself by default; a map folder its store and recorded reference images.
using PathExpansion = std::function<std::vector<NamedPath>(const std::filesystem::path& value, const std::string& option)>;

// The option names a file or folder the command reads (a folder: all of
// it), and the command also reads the files named VALUE + each suffix.
CLI::Option* Reads(CLI::Option* option, std::vector<std::string> suffixes = {});
// The option names a map folder or store (--map, --stats): the store file,
// and the reference image folder the map records.
CLI::Option* ReadsMap(CLI::Option* option);
// The option names a file or folder the command writes, and the command
// also writes OUT + each of `suffixes` beside it (OUT.lock is always added).
CLI::Option* Writes(CLI::Option* option, std::vector<std::string> suffixes = {});
// The command writes only OUT + each suffix (and OUT.lock), not OUT itself.
CLI::Option* WritesBeside(CLI::Option* option, std::vector<std::string> suffixes);

// The options RunCli's commands declare, for the duration of one RunCli
// (which nests: the demo runs commands through it).
class PathOptionScope {
 public:
  PathOptionScope();
  ~PathOptionScope();
  PathOptionScope(const PathOptionScope&) = delete;
  PathOptionScope& operator=(const PathOptionScope&) = delete;

  // Throws InputError if an output given on the command line collides with
  // one of the inputs given (only the chosen command's options are given).
  void Check() const;

  // For tests: whether `option` was declared as a path it reads or writes.
  bool Declared(const CLI::Option* option) const;

  struct Entry {
    const CLI::Option* option;
    bool output;
    bool writes_value;                  // outputs: the value itself is written too
    PathExpansion expand;               // inputs: what the value stands for
    std::vector<std::string> suffixes;  // outputs: the names derived from it
  };
  // The innermost scope; null outside RunCli (options are then not checked).
  static PathOptionScope* Current();
  void Add(Entry entry) { entries_.push_back(std::move(entry)); }
  const std::vector<Entry>& Entries() const { return entries_; }

 private:
  std::vector<Entry> entries_;
  PathOptionScope* outer_;
};

}  // namespace proca
