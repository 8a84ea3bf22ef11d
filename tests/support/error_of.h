// The message of the InputError a call throws; empty when it throws none.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "core/input_error.h"
#include "support/temp_dir.h"

namespace proca::testing {

inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A bad-input case: `content` written to `file`, and what the error says.
struct FileCase {
  const char* file;
  const char* content;
  const char* message;
};

// The message `read(path)` throws for a file `name` holding `content` (in a
// temporary folder) with the path cut off the front, so that a test reads
// ":3: ..."; "no error" when it throws none.
inline std::string FileErrorOf(const std::string& name, const std::string& content,
                               const std::function<void(const std::filesystem::path&)>& read) {
  TempDir dir;
  const std::filesystem::path path = dir.Write(name, content);
  try {
    read(path);
  } catch (const InputError& e) {
    return std::string(e.what()).substr(path.string().size());
  }
  return "no error";
}

}  // namespace proca::testing
