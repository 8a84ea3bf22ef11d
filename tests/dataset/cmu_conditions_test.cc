#include "dataset/cmu_conditions.h"

#include <gtest/gtest.h>

namespace proca {
namespace {

TEST(CmuConditionsTest, ImageTimestampGivesTheTraversal) {
  const std::optional<Condition> q = ConditionOfImage("img_00000_c0_1283359756047336us.jpg");
  ASSERT_TRUE(q.has_value());
  EXPECT_EQ(q->date, "2010-09-01");
  EXPECT_EQ(q->Label(), "Sunny + Foliage");
  const std::optional<Condition> ref = ConditionOfImage("slice3/database/img_00001_c1_1301934200717711us.jpg");
  ASSERT_TRUE(ref.has_value());
  EXPECT_TRUE(ref->IsReference());
  const std::optional<Condition> snow = ConditionOfImage("img_00000_c0_1292964074404253us.jpg");
  ASSERT_TRUE(snow.has_value());
  EXPECT_EQ(snow->WeatherColumn(), "Snow");
  EXPECT_EQ(snow->Label(), "Low Sun + No Foliage + Snow");
  EXPECT_EQ(ConditionByDate("2010-10-28").WeatherColumn(), "Overcast");
}

TEST(CmuConditionsTest, OtherNamesAndDatesHaveNone) {
  EXPECT_FALSE(ConditionOfImage("fountain_0001.png").has_value());
  EXPECT_FALSE(ConditionOfImage("img_00000_c0_1000000000000000us.jpg").has_value());  // 2001
  EXPECT_EQ(AllConditions().size(), 12u);
}

}  // namespace
}  // namespace proca
