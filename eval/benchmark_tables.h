// The paper's three tables for one method: accuracy at the benchmark's
// three thresholds by condition (Table I: Overcast, Sunny, Low Sun, Cloudy,
// Snow), by area (Table II: Urban, Suburban, Park) and by foliage (Table
// III: Foliage, Mixed Foliage, No Foliage), each with an "All" row.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "eval/accuracy_table.h"

namespace proca {

struct EvaluatedQuery {
  std::string name;  // CMU-Seasons image name (its timestamp gives the condition)
  int slice = 0;     // gives the area
  std::optional<PoseError> error;  // nullopt: no pose submitted
};

struct BenchmarkTables {
  std::vector<AccuracyRow> by_condition, by_area, by_foliage;
};

// Throws InputError for a query whose name has no CMU-Seasons condition or
// whose slice has no area.
BenchmarkTables ComputeBenchmarkTables(const std::vector<EvaluatedQuery>& queries);

inline const std::vector<std::string>& ConditionColumns() {
  static const std::vector<std::string> k = {"Overcast", "Sunny", "Low Sun", "Cloudy", "Snow"};
  return k;
}
inline const std::vector<std::string>& AreaColumns() {
  static const std::vector<std::string> k = {"Urban", "Suburban", "Park"};
  return k;
}
inline const std::vector<std::string>& FoliageColumns() {
  static const std::vector<std::string> k = {"Foliage", "Mixed Foliage", "No Foliage"};
  return k;
}

// The three tables in the paper's order: a title (also the JSON key proca
// eval writes), the columns before "All", and the rows in BenchmarkTables.
struct BenchmarkTableKind {
  const char* title;
  const std::vector<std::string>* columns;
  std::vector<AccuracyRow> BenchmarkTables::*rows;
};
inline const std::vector<BenchmarkTableKind>& BenchmarkTableKinds() {
  static const std::vector<BenchmarkTableKind> k = {
      {"Table I: by condition", &ConditionColumns(), &BenchmarkTables::by_condition},
      {"Table II: by area", &AreaColumns(), &BenchmarkTables::by_area},
      {"Table III: by foliage", &FoliageColumns(), &BenchmarkTables::by_foliage}};
  return k;
}

}  // namespace proca
