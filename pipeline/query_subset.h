// A reproducible share of a slice's queries: every Nth name in sorted order.
// `localize`, `baseline colmap` and `eval` apply the same rule with the same
// --query-stride, so rows computed on a subset stay comparable (the demo
// uses it to fit its time budget).
#pragma once

#include <algorithm>
#include <cstddef>
#include <set>
#include <string>
#include <vector>

#include "core/input_error.h"

namespace proca {

// The names of `items` (anything with a `name`), in order.
template <typename Item>
std::vector<std::string> NamesOf(const std::vector<Item>& items) {
  std::vector<std::string> names;
  for (const Item& i : items) names.push_back(i.name);
  return names;
}

// The items at `positions` (as --shard picks its part of a selection).
template <typename Item>
std::vector<Item> ItemsAt(const std::vector<Item>& items, const std::vector<std::size_t>& positions) {
  std::vector<Item> kept;
  for (std::size_t p : positions) kept.push_back(items.at(p));
  return kept;
}

inline std::set<std::string> EveryNthName(std::vector<std::string> names, int stride) {
  if (stride < 1) throw InputError("--query-stride must be at least 1");
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  std::set<std::string> kept;
  for (std::size_t i = 0; i < names.size(); i += static_cast<std::size_t>(stride)) kept.insert(names[i]);
  return kept;
}

// Keeps the items whose `name` member is among every Nth name; order is kept.
template <typename Item>
void KeepEveryNth(std::vector<Item>& items, int stride) {
  if (stride == 1) return;
  const std::set<std::string> kept = EveryNthName(NamesOf(items), stride);
  items.erase(std::remove_if(items.begin(), items.end(), [&](const Item& i) { return !kept.count(i.name); }),
              items.end());
}

}  // namespace proca
