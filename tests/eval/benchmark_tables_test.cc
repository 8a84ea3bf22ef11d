#include "eval/benchmark_tables.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"

namespace proca {
namespace {

TEST(BenchmarkTablesTest, GroupsByConditionAreaAndFoliage) {
  // 2010-09-01 Sunny + Foliage (slice 4, urban); 2010-12-21 Snow, no
  // foliage (slice 20, park), without a pose.
  const std::vector<EvaluatedQuery> q = {
      {"img_00001_c0_1283359756047336us.jpg", 4, PoseError{0.1, 0.5}},
      {"img_00002_c1_1292964074404253us.jpg", 20, std::nullopt},
  };
  const BenchmarkTables t = ComputeBenchmarkTables(q);
  ASSERT_EQ(t.by_condition.size(), 3u);
  EXPECT_EQ(t.by_condition[0].group, "Sunny");
  EXPECT_EQ(t.by_condition[0].accuracy.within[0], 1u);
  EXPECT_EQ(t.by_condition[1].group, "Snow");
  EXPECT_EQ(t.by_condition[1].accuracy.within[2], 0u);
  EXPECT_EQ(t.by_area[0].group, "Urban");
  EXPECT_EQ(t.by_area[1].group, "Park");
  EXPECT_EQ(t.by_foliage[0].group, "Foliage");
  EXPECT_EQ(t.by_foliage[1].group, "No Foliage");
  EXPECT_EQ(t.by_foliage.back().group, "All");
  EXPECT_DOUBLE_EQ(t.by_foliage.back().accuracy.Fraction(0), 0.5);
}

TEST(BenchmarkTablesTest, NamesWithoutAConditionAreRefused) {
  EXPECT_THAT([] { ComputeBenchmarkTables({{"photo.jpg", 4, std::nullopt}}); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("photo.jpg has no CMU-Seasons condition")));
}

}  // namespace
}  // namespace proca
