#include "pipeline/query_shard.h"

#include <algorithm>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/error_of.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::ErrorOf;

TEST(QueryShardTest, ParsesIOfNCountedFromZero) {
  const QueryShard s = ParseQueryShard("2/5");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 5);
  EXPECT_EQ(s.ToString(), "2/5");
  EXPECT_TRUE(ParseQueryShard("0/1").IsWhole());
  for (const char* bad : {"5/5", "-1/3", "1/0", "1", "1/", "/3", "a/3", "1/3x", "1.5/3", "+1/3", "1/+3", ""}) {
    EXPECT_THAT(ErrorOf([&] { ParseQueryShard(bad); }), HasSubstr("give I/N with 0 <= I < N")) << bad;
  }
}

// Single queries: every Nth name in sorted order from the I-th, as
// --query-stride counts; the parts are disjoint and together the whole.
TEST(QueryShardTest, SingleQueriesAreEveryNthNameFromTheIth) {
  const std::vector<std::string> names = {"e", "a", "d", "b", "g", "c", "f"};  // sorted: a b c d e f g
  const auto part = [&](int i) { return ShardPositions(names, {}, ShardUnit::kQuery, 0, {i, 3}); };
  EXPECT_THAT(part(0), ElementsAre(1, 2, 4));  // a d g
  EXPECT_THAT(part(1), ElementsAre(0, 3));     // e b: in selection order
  EXPECT_THAT(part(2), ElementsAre(5, 6));     // c f
}

TEST(QueryShardTest, PartsAreDisjointAndCompleteForEveryUnit) {
  std::vector<std::string> names;
  std::vector<double> times;
  for (int i = 0; i < 50; ++i) {
    for (const char* cam : {"c0", "c1"}) {
      names.push_back(std::string("img_") + std::to_string(i) + "_" + cam);
      times.push_back(i < 20 ? i : 100 + i);  // two stretches, 80 s apart
    }
  }
  for (ShardUnit unit : {ShardUnit::kQuery, ShardUnit::kFrame, ShardUnit::kStretch}) {
    for (int n : {1, 2, 3, 7, 150}) {
      std::multiset<std::size_t> seen;
      for (int i = 0; i < n; ++i) {
        for (std::size_t p : ShardPositions(names, times, unit, 10, {i, n})) seen.insert(p);
      }
      EXPECT_EQ(seen.size(), names.size()) << ShardUnitName(unit) << " " << n;
      EXPECT_EQ(std::set<std::size_t>(seen.begin(), seen.end()).size(), names.size()) << ShardUnitName(unit) << n;
    }
  }
}

TEST(QueryShardTest, FramesStayWholeAndTheLoadIsBalanced) {
  const std::vector<std::string> names = {"a0", "a1", "b0", "b1", "c0", "c1", "d0"};
  const std::vector<double> times = {1, 1, 2, 2, 3, 3, 4};
  EXPECT_THAT(ShardPositions(names, times, ShardUnit::kFrame, 10, {0, 2}), ElementsAre(0, 1, 4, 5));
  EXPECT_THAT(ShardPositions(names, times, ShardUnit::kFrame, 10, {1, 2}), ElementsAre(2, 3, 6));
}

// A stretch ends where the next query is more than the prior's gap later;
// stretches are dealt to the part with the fewest queries so far.
TEST(QueryShardTest, StretchesEndAtGapsLongerThanThePriorsMaxGap) {
  const std::vector<std::string> names = {"q1", "q2", "q3", "q4", "q5", "q6"};
  const std::vector<double> times = {0, 5, 15, 40, 50.5, 200};
  // Stretches: {0, 5, 15} (gaps of 10 or less), {40}, {50.5}, {200}.
  EXPECT_THAT(ShardPositions(names, times, ShardUnit::kStretch, 10, {0, 2}), ElementsAre(0, 1, 2));
  EXPECT_THAT(ShardPositions(names, times, ShardUnit::kStretch, 10, {1, 2}), ElementsAre(3, 4, 5));
  // With a longer gap everything is one stretch: one part gets it all.
  EXPECT_EQ(ShardPositions(names, times, ShardUnit::kStretch, 1000, {0, 2}).size(), 6u);
  EXPECT_TRUE(ShardPositions(names, times, ShardUnit::kStretch, 1000, {1, 2}).empty());
}

TEST(QueryShardTest, TheRecordIsReadBackAndABrokenOneIsNamed) {
  testing::TempDir dir;
  const std::vector<std::string> names = {"x", "y", "z"};
  const ShardRecord r =
      MakeShardRecord("localize", {1, 2}, ShardUnit::kFrame, names, {1, 2}, nlohmann::json{{"top_k", 10}});
  const std::filesystem::path out = dir / "part.txt";
  WriteShardRecord(out, r);
  const ShardRecord back = ReadShardRecord(out);
  EXPECT_EQ(back.command, "localize");
  EXPECT_EQ(back.shard.ToString(), "1/2");
  EXPECT_EQ(back.unit, ShardUnit::kFrame);
  EXPECT_EQ(back.selection_queries, 3u);
  EXPECT_EQ(back.selection_fingerprint, SelectionFingerprint(names));
  EXPECT_NE(back.selection_fingerprint, SelectionFingerprint({"x", "z", "y"}));
  EXPECT_THAT(back.queries, ElementsAre("y", "z"));
  EXPECT_THAT(back.positions, ElementsAre(1, 2));
  EXPECT_EQ(back.settings["top_k"], 10);
  EXPECT_THAT(ErrorOf([&] { ReadShardRecord(dir / "none.txt"); }),
              HasSubstr("none.txt.shard.json: missing: " + (dir / "none.txt").string() + " is not the output of"));
  dir.Write("bad.txt.shard.json", "{\"command\": \"localize\", \"shard\": \"3/2\"}");
  EXPECT_THAT(ErrorOf([&] { ReadShardRecord(dir / "bad.txt"); }), HasSubstr("bad.txt.shard.json: --shard 3/2"));
  dir.Write("cut.txt.shard.json", "{\"command\": \"localize\", \"shard\"");
  EXPECT_THAT(ErrorOf([&] { ReadShardRecord(dir / "cut.txt"); }), HasSubstr("cut.txt.shard.json: not a shard record"));
}

}  // namespace
}  // namespace proca
