#include "eval/error_curves.h"

#include <algorithm>

#include <gtest/gtest.h>

#include "core/input_error.h"

namespace proca {
namespace {

TEST(ErrorCurvesTest, LogSpacedThresholdsCoverTheRangeEvenly) {
  const std::vector<double> t = LogSpacedThresholds(0.01, 100, 20);
  ASSERT_EQ(t.size(), 81u);
  EXPECT_DOUBLE_EQ(t.front(), 0.01);
  EXPECT_DOUBLE_EQ(t[20], 0.1);
  EXPECT_DOUBLE_EQ(t[40], 1);
  EXPECT_DOUBLE_EQ(t.back(), 100);
  EXPECT_TRUE(std::is_sorted(t.begin(), t.end()));
  EXPECT_THROW(LogSpacedThresholds(0, 1, 10), InputError);
  EXPECT_THROW(LogSpacedThresholds(1, 1, 10), InputError);
  EXPECT_THROW(LogSpacedThresholds(1, 10, 0), InputError);
}

TEST(ErrorCurvesTest, TheDefaultThresholdsHoldTheBenchmarks) {
  const std::vector<double>& t = PositionCurveThresholds();
  EXPECT_EQ(t.size(), 84u);
  for (double b : {0.25, 0.5, 5.0}) EXPECT_NE(std::find(t.begin(), t.end(), b), t.end()) << b;
  EXPECT_TRUE(std::is_sorted(t.begin(), t.end()));
}

TEST(ErrorCurvesTest, ShareCountsPositionOnlyAndMissingPosesNever) {
  const std::vector<std::optional<PoseError>> errors = {
      PoseError{0.1, 50}, PoseError{0.5, 1}, PoseError{3, 1}, std::nullopt};
  const std::vector<double> share = CumulativePositionShare(errors, {0.05, 0.1, 0.5, 10, 1e9});
  EXPECT_EQ(share, (std::vector<double>{0, 25, 50, 75, 75}));  // the rotation error does not matter
  EXPECT_EQ(CumulativePositionShare({}, {1}), std::vector<double>{0});
}

}  // namespace
}  // namespace proca
