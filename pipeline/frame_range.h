// "FIRST:LAST" option values: a half-open range of sorted positions in a
// folder of frames (LAST empty: to the end), used to hold frames out of
// training and to evaluate on the held-out ones.
#pragma once

#include <string>
#include <vector>

#include "core/input_error.h"

namespace proca {

struct FrameRange {
  int first = 0, last = -1;  // last < 0: to the end

  // Throws InputError naming `option` for anything but FIRST:LAST.
  static FrameRange Parse(const std::string& text, const std::string& option) {
    FrameRange r;
    const std::size_t colon = text.find(':');
    try {
      if (colon == std::string::npos) throw std::invalid_argument("");
      r.first = std::stoi(text.substr(0, colon));
      const std::string last = text.substr(colon + 1);
      r.last = last.empty() ? -1 : std::stoi(last);
    } catch (const std::exception&) {
      throw InputError(option + " expects FIRST:LAST (sorted frame positions), got '" + text + "'");
    }
    if (r.first < 0 || (r.last >= 0 && r.last <= r.first)) {
      throw InputError(option + " " + text + ": needs 0 <= FIRST < LAST");
    }
    return r;
  }

  template <typename T>
  std::vector<T> Apply(const std::vector<T>& v) const {
    const std::size_t n = v.size();
    const std::size_t a = std::min<std::size_t>(first, n);
    const std::size_t b = last < 0 ? n : std::min<std::size_t>(last, n);
    return std::vector<T>(v.begin() + a, v.begin() + std::max(a, b));
  }
};

}  // namespace proca
