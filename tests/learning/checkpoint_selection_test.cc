#include "learning/checkpoint_selection.h"

#include <fstream>
#include <optional>

#include <nlohmann/json.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "core/text_io.h"
#include "learning/place_encoder.h"
#include "learning/proca_training.h"
#include "learning/training_fixture.h"
#include "support/error_of.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

using ::testing::HasSubstr;
using testing::ErrorOf;

// Two appearances driven along +x, one posed frame per metre, looking
// along the route.
TrainingSet PosedRoute(int frames, double direction = 1) {
  TrainingSet set;
  set.root = "route";
  set.appearances = {"A", "B"};
  for (int a = 0; a < 2; ++a) {
    set.domains.push_back({std::string("train") + set.appearances[a], a, false});
    set.images.emplace_back();
    set.places.emplace_back();
    for (int i = 0; i < frames; ++i) {
      set.images.back().push_back("route/" + set.appearances[a] + std::to_string(i) + ".png");
      PlaceLabel l;
      l.posed = true;
      l.centre[0] = direction * i;
      l.axis[0] = 1;
      set.places.back().push_back(l);
    }
  }
  set.first_position = {0, 0};
  return set;
}

// The last stretch is held out; the frames within the negative distance of
// it are in neither set, so no training image shows a held-out place.
TEST(CheckpointSelectionTest, HoldsOutTheRoutesLastStretchBeyondAMargin) {
  const PlaceRule rule = {1, 10, 2, 0.5};
  for (double direction : {1.0, -1.0}) {
    TrainingSet set = PosedRoute(20, direction);
    const HeldOutSet held = HoldOutForSelection(&set, 0.25, rule);
    ASSERT_EQ(held.images.size(), 10u);  // frames 15..19 of both appearances
    EXPECT_EQ(held.references, 5u);
    EXPECT_EQ(held.queries, 5u);
    EXPECT_EQ(held.dropped, 4u);  // frames 13 and 14: within 2 m
    for (const auto& domain : set.images) EXPECT_EQ(domain.size(), 13u);
    EXPECT_EQ(set.places[1].size(), 13u);
    for (const HeldOutImage& im : held.images) {
      for (const auto& domain : set.places) {
        for (const PlaceLabel& kept : domain) EXPECT_EQ(PlaceRelation(kept, im.label, rule), -1);
      }
    }
  }
}

TEST(CheckpointSelectionTest, ScoresRecallAtOneOfTheOtherAppearancesAgainstTheFirst) {
  const PlaceRule rule = {1, 10, 2, 0};
  TrainingSet set = PosedRoute(20);
  const HeldOutSet held = HoldOutForSelection(&set, 0.25, rule);
  const auto codes = [&](int shift) {
    std::vector<std::vector<float>> out;
    for (const HeldOutImage& im : held.images) {
      std::vector<float> c(40, 0.f);
      c[(static_cast<int>(im.label.centre[0]) + (im.appearance ? shift : 0)) % 40] = 1;
      out.push_back(c);
    }
    return out;
  };
  EXPECT_DOUBLE_EQ(HeldOutRecallAt1(held, codes(0), rule), 100);
  // Every query coded as the place three metres on: wrong for every one.
  EXPECT_DOUBLE_EQ(HeldOutRecallAt1(held, codes(3), rule), 0);
  // One code for all: every top-1 is the first reference, right for the
  // two queries within 1 m of it.
  const std::vector<std::vector<float>> same(held.images.size(), std::vector<float>(4, 0.5f));
  EXPECT_DOUBLE_EQ(HeldOutRecallAt1(held, same, rule), 40);
}

TEST(CheckpointSelectionTest, AlignedFramesHoldOutTheLastFrames) {
  TrainingSet set = PosedRoute(12);
  for (auto& domain : set.places) {
    for (std::size_t i = 0; i < domain.size(); ++i) domain[i] = PlaceLabel{false, {0, 0, 0}, {0, 0, 0}, int(i)};
  }
  const HeldOutSet held = HoldOutForSelection(&set, 0.25, {1, 10, 1, 0});
  EXPECT_EQ(held.images.size(), 6u);  // frames 9..11
  EXPECT_EQ(held.dropped, 4u);        // frames 7 and 8: within 2 frames
  EXPECT_EQ(set.images[0].size(), 7u);
}

TEST(CheckpointSelectionTest, RefusesWhatCannotBeScored) {
  TrainingSet unlabelled = PosedRoute(10);
  unlabelled.places.clear();
  EXPECT_THAT(ErrorOf([&] { HoldOutForSelection(&unlabelled, 0.2, {}); }), HasSubstr("needs place labels"));
  TrainingSet set = PosedRoute(10);
  EXPECT_THAT(ErrorOf([&] { HoldOutForSelection(&set, 0.6, {}); }), HasSubstr("at most 0.5"));
  // The second appearance driven the other way: no query has a reference.
  TrainingSet apart = PosedRoute(10);
  for (PlaceLabel& l : apart.places[1]) l.axis[0] = -1;
  EXPECT_THAT(ErrorOf([&] { HoldOutForSelection(&apart, 0.2, {}); }), HasSubstr("no query with a same-place image"));
}

ProcaTrainOptions SelectingRun(const std::filesystem::path& data, const std::filesystem::path& out, int iters) {
  ProcaTrainOptions o;
  o.data = data;
  o.out = out;
  o.iterations = iters;
  o.checkpoint_every = 2;
  o.keep_checkpoints = 1;
  o.grid_every = 0;
  o.labels.aligned_frames = 0;
  o.place.places = 2;
  o.selection.share = 0.25;
  return o;
}

// A selecting run scores each checkpoint, keeps the best as a file the
// pruning leaves alone, and that checkpoint is what the run folder loads.
TEST(CheckpointSelectionTest, TheSelectedCheckpointIsTheRunsModel) {
  testing::TempDir dir;
  testing::WriteDomainFolders(dir / "data", 12);
  const ProcaTrainSummary s = TrainProca(SelectingRun(dir / "data", dir / "run", 6));
  EXPECT_EQ(s.held_out_images, 6u);  // frames 9..11 of summer and winter
  EXPECT_EQ(s.held_out_queries, 3u);
  ASSERT_FALSE(s.selected.empty());
  EXPECT_TRUE(std::filesystem::is_regular_file(s.selected));
  EXPECT_EQ(ModelCheckpoint(dir / "run"), s.selected);
  EXPECT_EQ(PlaceEncoder::Load(dir / "run")->Checkpoint(), s.selected);
  std::ifstream in(SelectionFile(dir / "run"));
  const std::string record((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_THAT(record, HasSubstr("\"iteration\": 6"));  // the last of the three scores
  EXPECT_THAT(record, HasSubstr("\"iteration\": 2"));

  // A resume keeps selecting with the same share, and only with it.
  ProcaTrainOptions more = SelectingRun(dir / "data", dir / "run", 8);
  more.resume = true;
  more.selection.share = 0.3;
  EXPECT_THAT(ErrorOf([&] { TrainProca(more); }), HasSubstr("with --select-on"));
  more.selection.share = 0;
  EXPECT_THAT(ErrorOf([&] { TrainProca(more); }), HasSubstr("with --select-on"));
  more.selection.share = 0.25;
  EXPECT_FALSE(TrainProca(more).selected.empty());

  // A record that names a missing checkpoint, or one outside the run, is
  // refused, naming the record; so is one with a field missing.
  const std::optional<SelectionRecord> kept = ReadSelectionRecord(dir / "run");
  ASSERT_TRUE(kept.has_value());
  EXPECT_EQ(ModelCheckpoint(dir / "run").filename(), kept->checkpoint);
  const nlohmann::json good = nlohmann::json::parse(ReadWholeFile(SelectionFile(dir / "run")));
  const auto write = [&](const std::string& checkpoint) {
    nlohmann::json j = good;
    j["checkpoint"] = checkpoint;
    std::ofstream(SelectionFile(dir / "run")) << j.dump();
  };
  write("selected-iter-00000099.pt");
  EXPECT_THAT(ErrorOf([&] { ModelCheckpoint(dir / "run"); }), HasSubstr("selection.json: names the selected"));
  write("../../elsewhere.pt");
  EXPECT_THAT(ErrorOf([&] { ModelCheckpoint(dir / "run"); }), HasSubstr("outside"));
  std::ofstream(SelectionFile(dir / "run")) << R"({"checkpoint": ")" << kept->checkpoint << R"("})";
  EXPECT_THAT(ErrorOf([&] { ModelCheckpoint(dir / "run"); }), HasSubstr("is not a selection record"));
  std::ofstream(SelectionFile(dir / "run")) << "{";
  EXPECT_THAT(ErrorOf([&] { PlaceEncoder::Load(dir / "run"); }), HasSubstr("selection.json"));

  // A run without selection stands for its newest checkpoint, as before.
  ProcaTrainOptions plain = SelectingRun(dir / "data", dir / "plain", 4);
  plain.selection.share = 0;
  TrainProca(plain);
  EXPECT_EQ(ModelCheckpoint(dir / "plain").filename(), "iter-00000004.pt");
}

}  // namespace
}  // namespace proca
