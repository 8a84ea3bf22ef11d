// The place code's quality test: trained codes must beat untrained ones.
// Its own executable, so that ctest can start it first in a fresh build
// (its COST): among pipeline_tests' tests, discovered one by one, it was
// started last and ran alone for two minutes at the end of the suite.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "pipeline/cli.h"
#include "support/proca_cli.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

using ::testing::HasSubstr;
using testing::CliRun;
using testing::Proca;

double RecallAt(const std::filesystem::path& report, const std::string& k) {
  std::ifstream in(report);
  std::stringstream text;
  text << in.rdbuf();
  // "group": "All" is the last row; its recall object follows.
  const std::string s = text.str();
  const std::size_t all = s.rfind("\"All\"");
  const std::size_t at = s.find("\"" + k + "\":", all == std::string::npos ? 0 : all);
  if (all == std::string::npos || at == std::string::npos) return -1;
  return std::stod(s.substr(at + k.size() + 3));
}

// R@1 of a recall report's query group ("All", "Sunny", ...); -1 if absent.
double GroupRecallAt1(const std::filesystem::path& report, const std::string& group) {
  std::ifstream in(report);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) return -1;
  for (const auto& r : j.value("rows", nlohmann::json::array())) {
    if (r.value("group", "") == group) return r["recall"].value("R@1", -1.0);
  }
  return -1;
}

// Training must teach the place code something an untrained encoder does
// not have. An untrained encoder's random features already act as a
// thumbnail (R@1 about 70 here), so a bound against chance passes a
// training that learns nothing; this one compares each variant's trained
// run with its own untrained one (1 iteration) on a tiny world of a seed
// no other test uses, both slices. Measured on this machine (R@1, mean
// of slices 3 and 20): "all" 71.7 -> 80.8, PROCA 67.5 -> 79.2 after 100
// iterations; the same 100 iterations without the place term (a training
// that learns no place, --weight place_contrastive=0) are the broken case
// this must fail on (docs/experiments/2026-12-25-selection-protocol.md).
TEST(PlaceCodeTest, TrainedPlaceCodesBeatTheUntrainedEncoder) {
  testing::TempDir dir;
  const std::string data = (dir / "d").string();
  ASSERT_EQ(Proca({"synth", "--preset", "tiny", "--seed", "7", "--train-frames", "24", "--out", data}).code, kExitOk);
  const auto mean_recall = [&](const std::string& run, const std::string& tag) {
    double sum = 0;
    for (const char* slice : {"3", "20"}) {
      const std::string report = (dir / (tag + slice + ".json")).string();
      const CliRun r = Proca({"recall", "--dataset", data, "--slice", slice, "--retrieval", "proca", "--model", run,
                              "--max-distance", "2", "--ks", "1,5", "--report", report});
      EXPECT_EQ(r.code, kExitOk) << r.err;
      sum += GroupRecallAt1(report, "All");
    }
    return sum / 2;
  };
  for (const char* variant : {"all", "full"}) {
    double recall[2] = {0, 0};
    for (int trained = 0; trained < 2; ++trained) {
      const std::string run = (dir / (std::string(variant) + (trained ? "-trained" : "-untrained"))).string();
      const CliRun t = Proca({"train", "--data", data + "/training", "--variant", variant, "--out", run, "--iters",
                              trained ? "100" : "1", "--lr", "5e-4", "--place-lr", "2e-4", "--grid-every", "0"});
      ASSERT_EQ(t.code, kExitOk) << t.err;
      EXPECT_THAT(t.err, HasSubstr("contrastive place term from poses"));
      recall[trained] = mean_recall(run, std::string(variant) + (trained ? "-t" : "-u"));
    }
    EXPECT_GT(recall[1], recall[0] + 5.0) << variant << ": untrained " << recall[0] << ", trained " << recall[1];
    if (std::string(variant) != "all") continue;
    // Re-ranked by the aligned place maps, the top 5 stay the top 5 (only
    // their order changes) and the first stays a place near the query.
    const std::string run = (dir / "all-trained").string();
    const std::string plain = (dir / "plain.json").string(), reranked = (dir / "rr.json").string();
    for (const auto& [report, extra] : {std::pair<std::string, std::string>{plain, "0"}, {reranked, "5"}}) {
      const CliRun r = Proca({"recall", "--dataset", data, "--slice", "3", "--retrieval", "proca", "--model", run,
                              "--max-distance", "2", "--ks", "1,5", "--rerank", extra, "--report", report});
      ASSERT_EQ(r.code, kExitOk) << r.err;
    }
    EXPECT_DOUBLE_EQ(RecallAt(reranked, "R@5"), RecallAt(plain, "R@5"));
    EXPECT_GT(RecallAt(reranked, "R@1"), RecallAt(plain, "R@1") - 10.0);
  }
}

}  // namespace
}  // namespace proca
