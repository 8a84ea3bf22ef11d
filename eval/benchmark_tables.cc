#include "eval/benchmark_tables.h"

#include "core/input_error.h"
#include "dataset/cmu_conditions.h"
#include "dataset/cmu_dataset.h"

namespace proca {

BenchmarkTables ComputeBenchmarkTables(const std::vector<EvaluatedQuery>& queries) {
  std::vector<GroupedOutcome> condition, area, foliage;
  for (const EvaluatedQuery& q : queries) {
    const std::optional<Condition> c = ConditionOfImage(q.name);
    if (!c) throw InputError("query " + q.name + " has no CMU-Seasons condition (date of its timestamp)");
    condition.push_back({c->WeatherColumn(), q.error});
    area.push_back({std::string(AreaName(AreaOfSlice(q.slice))), q.error});
    foliage.push_back({FoliageName(c->foliage), q.error});
  }
  return {AccuracyByGroup(condition, ConditionColumns()), AccuracyByGroup(area, AreaColumns()),
          AccuracyByGroup(foliage, FoliageColumns())};
}

}  // namespace proca
