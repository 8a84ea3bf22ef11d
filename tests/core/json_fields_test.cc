#include "core/json_fields.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace proca {
namespace {

using nlohmann::json;

TEST(JsonFieldsTest, IntegersOnlyWithinRange) {
  EXPECT_EQ(JsonInt(json(8)), 8);
  EXPECT_EQ(JsonInt(json(-3)), -3);
  EXPECT_EQ(JsonInt(json(16.0)), 16);  // an integral float is an integer
  for (const json& bad : {json(1.8e76), json(8.5), json(4294967296LL), json(-4294967296LL),
                          json(std::numeric_limits<double>::infinity()), json("8"), json(nullptr)}) {
    EXPECT_THROW(JsonInt(bad), json::type_error) << bad.dump();
  }
  EXPECT_EQ(JsonIntOr(json{{"a", 2}}, "a", 7), 2);
  EXPECT_EQ(JsonIntOr(json{{"b", 2}}, "a", 7), 7);
  EXPECT_EQ(JsonIntOr(json::array(), "a", 7), 7);
}

TEST(JsonFieldsTest, FloatsOnlyFiniteAndWithinRange) {
  EXPECT_EQ(JsonFloat(json(0.5)), 0.5f);
  EXPECT_EQ(JsonFloat(json(4)), 4.0f);
  EXPECT_THAT(JsonFloats(json{4, 6, 8}), ::testing::ElementsAre(4.0f, 6.0f, 8.0f));
  for (const json& bad : {json(1e300), json(-1e39), json("4"), json(nullptr)}) {
    EXPECT_THROW(JsonFloat(bad), json::type_error) << bad.dump();
  }
  EXPECT_THROW(JsonFloats(json(4)), json::type_error);
  EXPECT_THROW(JsonFloats(json{4, 1e300}), json::type_error);
}

}  // namespace
}  // namespace proca
