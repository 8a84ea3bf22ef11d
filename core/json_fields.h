// Numbers read from JSON files a user can edit (manifests, descriptor and
// run configs, logs). nlohmann's get<int>() casts a floating-point value,
// which is undefined behaviour past int's range (fuzzing found a version
// field of 1.8e76); these accept only integral values within range and
// otherwise throw nlohmann's own type_error, which every reader already
// reports as a bad field of its file. Header-only: core itself does not
// link nlohmann.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace proca {

inline int JsonInt(const nlohmann::json& v) {
  constexpr double kMax = std::numeric_limits<int>::max(), kMin = std::numeric_limits<int>::min();
  double d = std::nan("");
  if (v.is_number_unsigned()) {
    const std::uint64_t u = v.get<std::uint64_t>();
    if (u <= static_cast<std::uint64_t>(kMax)) return static_cast<int>(u);
  } else if (v.is_number_integer()) {
    const std::int64_t i = v.get<std::int64_t>();
    if (i >= kMin && i <= kMax) return static_cast<int>(i);
  } else if (v.is_number_float()) {
    d = v.get<double>();
    if (std::isfinite(d) && d == std::floor(d) && d >= kMin && d <= kMax) return static_cast<int>(d);
  }
  throw nlohmann::json::type_error::create(302, "expected an integer within int's range, got " + v.dump(), nullptr);
}

// A finite number within float's range, the same way (a double past it
// would be cast, undefined as well).
inline float JsonFloat(const nlohmann::json& v) {
  if (v.is_number()) {
    const double d = v.get<double>();
    if (std::isfinite(d) && std::abs(d) <= std::numeric_limits<float>::max()) return static_cast<float>(d);
  }
  throw nlohmann::json::type_error::create(302, "expected a finite number within float's range, got " + v.dump(),
                                           nullptr);
}

inline std::vector<float> JsonFloats(const nlohmann::json& v) {
  if (!v.is_array()) throw nlohmann::json::type_error::create(302, "expected an array, got " + v.dump(), nullptr);
  std::vector<float> out;
  for (const nlohmann::json& x : v) out.push_back(JsonFloat(x));
  return out;
}

// j[key] as JsonInt, or `fallback` when j has no such key.
inline int JsonIntOr(const nlohmann::json& j, const std::string& key, int fallback) {
  return j.is_object() && j.contains(key) ? JsonInt(j.at(key)) : fallback;
}

}  // namespace proca
