#include "eval/accuracy_table.h"

#include <algorithm>

#include "core/statistics.h"

namespace proca {

namespace {

AccuracyRow Row(const std::string& group, const std::vector<const GroupedOutcome*>& members) {
  AccuracyRow row;
  row.group = group;
  std::vector<std::optional<PoseError>> errors;
  std::vector<double> pos, rot;
  for (const GroupedOutcome* m : members) {
    errors.push_back(m->error);
    if (m->error) {
      pos.push_back(m->error->position_m);
      rot.push_back(m->error->rotation_deg);
    }
  }
  row.accuracy = ComputeAccuracy(errors);
  row.median_position_m = Median(pos);
  row.median_rotation_deg = Median(rot);
  return row;
}

}  // namespace

std::vector<AccuracyRow> AccuracyByGroup(const std::vector<GroupedOutcome>& outcomes,
                                         const std::vector<std::string>& order) {
  std::vector<std::string> groups = order;
  for (const GroupedOutcome& o : outcomes) {
    if (std::find(groups.begin(), groups.end(), o.group) == groups.end()) groups.push_back(o.group);
  }
  std::vector<AccuracyRow> rows;
  std::vector<const GroupedOutcome*> all;
  for (const GroupedOutcome& o : outcomes) all.push_back(&o);
  for (const std::string& g : groups) {
    std::vector<const GroupedOutcome*> members;
    for (const GroupedOutcome& o : outcomes) {
      if (o.group == g) members.push_back(&o);
    }
    if (!members.empty()) rows.push_back(Row(g, members));
  }
  rows.push_back(Row("All", all));
  return rows;
}

}  // namespace proca
