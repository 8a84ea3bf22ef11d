// The message of the InputError a call throws; empty when it throws none.
#pragma once

#include <functional>
#include <string>

#include "core/input_error.h"

namespace proca::testing {

inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace proca::testing
