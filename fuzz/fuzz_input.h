// What every fuzz target shares: the input written to files (the parsers
// read paths, as the commands do), and the rule that a parser may reject
// input only with InputError. Any other exception escapes to libFuzzer,
// which reports it as a crash, as it does a sanitizer error, a timeout or
// running out of memory.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include <unistd.h>

#include "core/input_error.h"
#include "core/text_io.h"

namespace proca::fuzz {

// A folder of this process (in /dev/shm when there is one: no disk
// writes at a million executions), emptied before each input.
inline const std::filesystem::path& WorkDir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path shm = "/dev/shm";
    const std::filesystem::path base = std::filesystem::is_directory(shm) ? shm : std::filesystem::temp_directory_path();
    std::filesystem::path d = base / ("proca-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(WorkDir(), ec);
    });
    return d;
  }();
  return dir;
}

inline void ClearWorkDir() {
  for (const auto& e : std::filesystem::directory_iterator(WorkDir())) std::filesystem::remove_all(e.path());
}

// Writes `bytes` to WorkDir()/name (sub-folders created); returns the path.
inline std::filesystem::path WriteFile(const std::string& name, std::string_view bytes) {
  const std::filesystem::path p = WorkDir() / name;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return p;
}

// Several files from one input: the parts between separator lines "====\n",
// so a seed corpus of real files stays readable (and a mutation can move
// bytes between them). Missing parts are empty.
inline std::vector<std::string_view> SplitParts(const std::uint8_t* data, std::size_t size, std::size_t parts) {
  std::vector<std::string_view> out;
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  constexpr std::string_view kSeparator = "\n====\n";
  while (out.size() + 1 < parts) {
    const std::size_t at = rest.find(kSeparator);
    if (at == std::string_view::npos) break;
    out.push_back(rest.substr(0, at));
    rest.remove_prefix(at + kSeparator.size());
  }
  out.push_back(rest);
  out.resize(parts);
  return out;
}

// A fresh work folder holding the input's parts (SplitParts) as the files
// `names`, in order; returns their paths.
inline std::vector<std::filesystem::path> WriteParts(const std::uint8_t* data, std::size_t size,
                                                     const std::vector<std::string>& names) {
  ClearWorkDir();
  const std::vector<std::string_view> parts = SplitParts(data, size, names.size());
  std::vector<std::filesystem::path> paths;
  for (std::size_t i = 0; i < names.size(); ++i) paths.push_back(WriteFile(names[i], parts[i]));
  return paths;
}

// Checksummed formats: a mutation almost never keeps the checksum right,
// so half of the inputs (odd first byte, which is dropped) get theirs
// recomputed and reach the parser behind it; the other half test the
// checks themselves.
inline bool FixChecksum(std::string_view* bytes) {
  if (bytes->empty()) return false;
  const bool fix = (static_cast<unsigned char>(bytes->front()) & 1) != 0;
  bytes->remove_prefix(1);
  return fix;
}

// The float-matrix layout (retrieval/float_matrix_io.h): the trailing 8
// bytes are the FNV-1a hash of all before them.
inline std::string WithTrailingChecksum(std::string_view bytes) {
  std::string out(bytes);
  if (out.size() < 8) return out;
  const std::uint64_t sum = Fnv1a64(out.data(), out.size() - 8);
  std::memcpy(out.data() + out.size() - 8, &sum, sizeof sum);
  return out;
}

// Runs `parse`; InputError is the expected rejection of bad input.
template <typename F>
void ExpectOnlyInputError(F&& parse) {
  try {
    parse();
  } catch (const InputError&) {
  }
}

}  // namespace proca::fuzz
