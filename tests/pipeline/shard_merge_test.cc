// `localize --shard I/N` and `proca merge` on the tiny preset: the merged
// parts equal one run byte for byte (single queries, and rig frames with
// the sequence prior), a resumed whole run finds every query done, and
// merge refuses gaps, overlaps and parts of other runs.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "pipeline/cli.h"
#include "support/proca_cli.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using testing::CliRun;
using testing::Proca;

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class ShardMergeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir;
    ASSERT_EQ(Proca({"synth", "--preset", "tiny", "--reference-frames", "8", "--train-frames", "2", "--out",
                     Data()})
                  .code,
              kExitOk);
    const CliRun built = Proca({"map", "--dataset", Data(), "--slice", "3", "--out", Map()});
    ASSERT_EQ(built.code, kExitOk) << built.err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string Data() { return (*dir_ / "d").string(); }
  static std::string Map() { return (*dir_ / "m").string(); }
  static std::string Out(const std::string& name) { return (*dir_ / name).string(); }

  // localize on slice 3 with `extra`, into `out`.
  static CliRun Localize(const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> args = {"localize",  "--map", Map(), "--dataset", Data(), "--slice", "3",
                                     "--retrieval", "oracle", "--threads", "2", "--out", out};
    args.insert(args.end(), extra.begin(), extra.end());
    return Proca(args);
  }

  // The parts of a run with `extra` cut `n` ways, then merged into `merged`.
  static void RunInParts(const std::string& name, int n, const std::vector<std::string>& extra,
                         std::vector<std::string>* parts) {
    for (int i = 0; i < n; ++i) {
      parts->push_back(Out(name + "-part" + std::to_string(i) + ".txt"));
      std::vector<std::string> args = extra;
      args.insert(args.end(), {"--shard", std::to_string(i) + "/" + std::to_string(n)});
      const CliRun r = Localize(parts->back(), args);
      ASSERT_EQ(r.code, kExitOk) << r.err;
      EXPECT_THAT(r.err, HasSubstr("shard " + std::to_string(i) + "/" + std::to_string(n) + ": "));
    }
  }

  static testing::TempDir* dir_;
};

testing::TempDir* ShardMergeTest::dir_ = nullptr;

TEST_F(ShardMergeTest, MergedPartsEqualOneRunByteForByte) {
  const std::vector<std::string> extra = {"--query-stride", "2"};
  const std::string whole = Out("whole.txt");
  const CliRun one = Localize(whole, extra);
  ASSERT_EQ(one.code, kExitOk) << one.err;
  std::vector<std::string> parts;
  ASSERT_NO_FATAL_FAILURE(RunInParts("single", 3, extra, &parts));
  const std::string merged = Out("merged.txt");
  std::vector<std::string> args = {"merge", parts[2], parts[0], parts[1], "--out", merged};  // any order
  const CliRun m = Proca(args);
  ASSERT_EQ(m.code, kExitOk) << m.err;
  EXPECT_THAT(m.out, HasSubstr("merged 3 parts of a localize run: 30 queries"));
  EXPECT_FALSE(Read(whole).empty());
  EXPECT_EQ(Read(merged), Read(whole));
  EXPECT_EQ(Read(merged + ".poses.csv"), Read(whole + ".poses.csv"));
  // The merged log is a whole run's: localize on it finds every query done
  // and writes the same submission.
  const CliRun resumed = Localize(merged, extra);
  ASSERT_EQ(resumed.code, kExitOk) << resumed.err;
  EXPECT_THAT(resumed.err, HasSubstr("resuming, 30 queries done earlier"));
  EXPECT_EQ(Read(merged), Read(whole));

  // Refused: a gap, a part twice, parts of another run, an unfinished part.
  CliRun r = Proca({"merge", parts[0], parts[1], "--out", Out("gap.txt")});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr("gap: part(s) 2 of 3 missing"));
  r = Proca({"merge", parts[0], parts[1], parts[1], parts[2], "--out", Out("twice.txt")});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr("overlap: part 1/3 is given twice"));
  const std::string other = Out("other-part1.txt");
  ASSERT_EQ(Localize(other, {"--query-stride", "2", "--top-k", "5", "--shard", "1/3"}).code, kExitOk);
  r = Proca({"merge", parts[0], other, parts[2], "--out", Out("mixed.txt")});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr("ran with other settings than"));
  EXPECT_THAT(r.err, HasSubstr("top_k 10 (now 5)"));
  const std::string strided = Out("strided-part1.txt");
  ASSERT_EQ(Localize(strided, {"--query-stride", "3", "--shard", "1/3"}).code, kExitOk);
  r = Proca({"merge", parts[0], strided, parts[2], "--out", Out("mixed.txt")});
  EXPECT_THAT(r.err, HasSubstr("was cut from another selection of queries (20, by query) than"));
  r = Proca({"merge", parts[0], whole, parts[2], "--out", Out("mixed.txt")});
  EXPECT_THAT(r.err, HasSubstr("whole.txt.shard.json: missing:"));
  // A record edited to claim another part's query is an overlap.
  {
    nlohmann::json j = nlohmann::json::parse(Read(parts[1] + ".shard.json"));
    const nlohmann::json first = nlohmann::json::parse(Read(parts[0] + ".shard.json"))["queries"][0];
    j["queries"].push_back(first);
    std::ofstream(Out("edited.txt.shard.json")) << j.dump();
    fs::copy_file(parts[1], Out("edited.txt"));
  }
  r = Proca({"merge", parts[0], Out("edited.txt"), parts[2], "--out", Out("edited-merge.txt")});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr("overlap: query"));
  EXPECT_FALSE(fs::exists(Out("edited-merge.txt")));
  // A part resumed with another part number is refused (its log is another part's).
  r = Localize(parts[0], {"--query-stride", "2", "--shard", "1/3"});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr("shard \"0/3\" (now \"1/3\")"));
  EXPECT_EQ(Proca({"localize", "--map", Map(), "--dataset", Data(), "--slice", "3", "--out", Out("x.txt"),
                   "--shard", "3/3"})
                .code,
            kExitUsage);
}

// Rule 2 of docs/formats.md: a merged or resumed result is never stale.
// merge reads each part's log where its record says it was written and
// checks the part's submission against it; localize redoes a query whose
// image or camera changed since its log line.
TEST_F(ShardMergeTest, MergedAndResumedPosesAreNeverStale) {
  const std::vector<std::string> extra = {"--query-stride", "3"};
  const std::string whole = Out("stale-whole.txt");
  ASSERT_EQ(Localize(whole, extra).code, kExitOk);
  std::vector<std::string> parts;
  ASSERT_NO_FATAL_FAILURE(RunInParts("stale", 2, extra, &parts));
  // A part cut short, or with a pose edited, is refused naming the part.
  const std::string good = Read(parts[1]);
  std::ofstream(parts[1]) << good.substr(0, good.find('\n') + 1);
  CliRun r = Proca({"merge", parts[0], parts[1], "--out", Out("cut.txt")});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr(parts[1] + ": has 1 poses, its log"));
  EXPECT_FALSE(fs::exists(Out("cut.txt")));
  {
    std::istringstream first(good.substr(0, good.find('\n')));
    std::string name;
    double v[7];
    first >> name >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5] >> v[6];
    std::ofstream edited(parts[1]);
    edited.precision(17);
    edited << name << ' ' << v[0] << ' ' << v[1] << ' ' << v[2] << ' ' << v[3] << ' ' << v[4] + 0.01 << ' ' << v[5]
           << ' ' << v[6] << good.substr(good.find('\n'));  // the first pose moved 1 cm
  }
  r = Proca({"merge", parts[0], parts[1], "--out", Out("pose-edited.txt")});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr("is not the one its log"));
  std::ofstream(parts[1]) << good;
  // A part re-run into another log (its first log from other settings left
  // beside it) is merged from the log its record names.
  const std::string p1 = parts[1];
  fs::remove(p1 + ".shard.json");
  ASSERT_EQ(Localize(Out("stale-topk.txt"), {"--query-stride", "3", "--top-k", "3", "--shard", "1/2"}).code, kExitOk);
  fs::copy_file(Out("stale-topk.txt.jsonl"), p1 + ".jsonl", fs::copy_options::overwrite_existing);
  fs::copy_file(Out("stale-topk.txt.jsonl.settings.json"), p1 + ".jsonl.settings.json",
                fs::copy_options::overwrite_existing);
  ASSERT_EQ(Localize(p1, {"--query-stride", "3", "--shard", "1/2", "--log", Out("fresh.jsonl")}).code, kExitOk);
  const std::string merged = Out("stale-merged.txt");
  r = Proca({"merge", parts[0], p1, "--out", merged});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(Read(merged), Read(whole));
  EXPECT_EQ(Read(merged + ".poses.csv"), Read(whole + ".poses.csv"));
  // The log a record names, changed since, is refused.
  std::ofstream(Out("fresh.jsonl"), std::ios::app) << "\n";
  r = Proca({"merge", parts[0], p1, "--out", merged});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr("fresh.jsonl: changed since part"));
  // --out onto an unrelated file, or onto another run's merge, is refused.
  const std::string mine = (*dir_ / "mine.txt").string();
  std::ofstream(mine) << "my notes\n";
  r = Proca({"merge", parts[0], parts[1], "--out", mine});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr("exists and is not an earlier merge of this run"));
  EXPECT_EQ(Read(mine), "my notes\n");
  const std::string topk_log = Out("stale-topk.txt.jsonl");  // another run's log
  const std::string log_before = Read(topk_log);
  r = Proca({"merge", parts[0], parts[1], "--out", topk_log});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr("exists and is not an earlier merge of this run"));
  EXPECT_EQ(Read(topk_log), log_before);

  // localize resumed after a query's image was replaced: that query (and
  // only it, without --sequence) is localized again.
  const testing::TempDir copy;
  fs::copy(Data(), copy / "d", fs::copy_options::recursive);
  std::vector<std::string> names;  // the slice's queries in the order localize takes them
  {
    std::ifstream list(copy / "d" / "slice3" / "test-images-slice3.txt");
    for (std::string line; std::getline(list, line);) {
      if (!line.empty() && line[0] != '#') names.push_back(fs::path(line.substr(0, line.find(' '))).filename());
    }
  }
  ASSERT_GT(names.size(), 10u);
  const std::vector<std::string> args = {"localize", "--map", Map(), "--dataset", (copy / "d").string(), "--slice",
                                         "3", "--retrieval", "oracle", "--limit", "4", "--out",
                                         (copy / "p.txt").string()};
  ASSERT_EQ(Proca(args).code, kExitOk);
  fs::copy_file(copy / "d" / "slice3" / "query" / names[10], copy / "d" / "slice3" / "query" / names[1],
                fs::copy_options::overwrite_existing);
  r = Proca(args);
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_THAT(r.err, HasSubstr("1 queries done earlier are localized again: their inputs changed"));
  EXPECT_THAT(r.err, HasSubstr("resuming, 3 queries done earlier"));
  // One line more in the log: the replaced query's, with its new input.
  const std::string log = Read(copy / "p.txt.jsonl");
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 5);
}

// With --rig and --sequence the parts are whole frames within whole
// stretches of the traversal, so the prior sees what one run sees.
TEST_F(ShardMergeTest, RigSequencePartsKeepFramesAndStretchesWhole) {
  const std::vector<std::string> extra = {"--sequence", "--rig"};
  const std::string whole = Out("rig-whole.txt");
  const CliRun one = Localize(whole, extra);
  ASSERT_EQ(one.code, kExitOk) << one.err;
  std::vector<std::string> parts;
  ASSERT_NO_FATAL_FAILURE(RunInParts("rig", 2, extra, &parts));
  std::set<std::string> seen;
  for (const std::string& p : parts) {
    const nlohmann::json record = nlohmann::json::parse(Read(p + ".shard.json"));
    EXPECT_EQ(record["unit"], "stretch");
    EXPECT_FALSE(record["queries"].empty()) << "the tiny world has more than one stretch";
    for (const nlohmann::json& q : record["queries"]) seen.insert(q[1].get<std::string>());
  }
  EXPECT_EQ(seen.size(), 60u);
  const std::string merged = Out("rig-merged.txt");
  const CliRun m = Proca({"merge", parts[0], parts[1], "--out", merged});
  ASSERT_EQ(m.code, kExitOk) << m.err;
  EXPECT_EQ(Read(merged), Read(whole));
  EXPECT_EQ(Read(merged + ".poses.csv"), Read(whole + ".poses.csv"));
}

}  // namespace
}  // namespace proca
