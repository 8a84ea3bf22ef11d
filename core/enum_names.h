#pragma once
// An enum's names kept in one table of {value, name} pairs, so that the
// name an enum prints, the name it is read from and the list a flag offers
// cannot disagree.
//   constexpr std::pair<Mode, const char*> kModeNames[] = {{Mode::kA, "a"}, ...};
//   NameIn(kModeNames, mode)  ValueNamed(kModeNames, "a")  NamesIn(kModeNames)

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace proca {

template <typename Enum, std::size_t N>
std::string_view NameIn(const std::pair<Enum, const char*> (&table)[N], Enum value) {
  for (const auto& [v, name] : table) {
    if (v == value) return name;
  }
  return "?";  // a value cast from outside the enum's list
}

template <typename Enum, std::size_t N>
std::optional<Enum> ValueNamed(const std::pair<Enum, const char*> (&table)[N], std::string_view name) {
  for (const auto& [v, n] : table) {
    if (name == n) return v;
  }
  return std::nullopt;
}

template <typename Enum, std::size_t N>
std::vector<std::string> NamesIn(const std::pair<Enum, const char*> (&table)[N]) {
  std::vector<std::string> names;
  for (const auto& entry : table) names.emplace_back(entry.second);
  return names;
}

// "a, b, c": the known names, for an error message.
template <typename Enum, std::size_t N>
std::string KnownNamesIn(const std::pair<Enum, const char*> (&table)[N]) {
  std::string known;
  for (const auto& entry : table) known += (known.empty() ? "" : ", ") + std::string(entry.second);
  return known;
}

}  // namespace proca
