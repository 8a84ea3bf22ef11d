// The error type for bad user input: a malformed file, an unknown camera
// model, an impossible option. The command line prints what() as one line and
// exits non-zero; anything else that escapes is a bug.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace proca {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}

  // "FILE:LINE: MESSAGE", the form compilers use, so editors can jump to it.
  static InputError AtLine(const std::string& file, std::size_t line,
                           const std::string& message) {
    return InputError(file + ":" + std::to_string(line) + ": " + message);
  }
  // "FILE: MESSAGE", for errors that concern the file as a whole.
  static InputError InFile(const std::string& file, const std::string& message) {
    return InputError(file + ": " + message);
  }
};

}  // namespace proca
