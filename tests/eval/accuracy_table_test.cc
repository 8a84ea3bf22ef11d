#include "eval/accuracy_table.h"

#include <gtest/gtest.h>

namespace proca {
namespace {

TEST(AccuracyTableTest, GroupsInTheGivenOrderThenAllWithMissingAsFailures) {
  const std::vector<GroupedOutcome> outcomes = {
      {"Sunny", PoseError{0.1, 1.0}},  {"Snow", PoseError{0.4, 4.0}}, {"Sunny", std::nullopt},
      {"Sunny", PoseError{3.0, 9.0}}, {"Other", PoseError{10, 20}},
  };
  const std::vector<AccuracyRow> rows = AccuracyByGroup(outcomes, {"Overcast", "Sunny", "Snow"});
  ASSERT_EQ(rows.size(), 4u);  // Overcast has no queries
  EXPECT_EQ(rows[0].group, "Sunny");
  EXPECT_EQ(rows[0].accuracy.num_queries, 3u);
  EXPECT_EQ(rows[0].accuracy.within, (std::vector<std::size_t>{1, 1, 2}));
  EXPECT_DOUBLE_EQ(rows[0].median_position_m, 3.0);  // of the two with a pose: upper median
  EXPECT_EQ(rows[1].group, "Snow");
  EXPECT_EQ(rows[1].accuracy.within, (std::vector<std::size_t>{0, 1, 1}));
  EXPECT_EQ(rows[2].group, "Other");
  EXPECT_EQ(rows[3].group, "All");
  EXPECT_EQ(rows[3].accuracy.num_queries, 5u);
  EXPECT_EQ(rows[3].accuracy.within, (std::vector<std::size_t>{1, 2, 3}));
}

}  // namespace
}  // namespace proca
