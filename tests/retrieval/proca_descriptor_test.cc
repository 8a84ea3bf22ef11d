// The PROCA place code as a retrieval descriptor, from a run trained for a
// few iterations on images the test writes.
#include <cmath>
#include <fstream>
#include <numeric>

#include <gmock/gmock.h>
#include <nlohmann/json.hpp>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "dataset/color_image.h"
#include "learning/proca_config.h"
#include "learning/proca_training.h"
#include "learning/training_fixture.h"
#include "retrieval/global_descriptor.h"
#include "retrieval/place_index.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A three-iteration run on six frames of two domains in `dir`: enough to
// have a model, not to retrieve.
ProcaTrainOptions ShortRun(const fs::path& dir) {
  testing::WriteDomainFolders(dir / "data", 6);
  ProcaTrainOptions t;
  t.data = dir / "data";
  t.out = dir / "run";
  t.iterations = 3;
  t.grid_every = 0;
  return t;
}

class ProcaDescriptorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    TrainProca(ShortRun(dir_.path()));
    for (int i = 0; i < 6; ++i) refs_.push_back(dir_ / "data" / (i % 2 ? "winter" : "summer") / ("frame" + std::to_string(i) + ".png"));
  }
  DescriptorOptions Options(const std::string& kind) const {
    DescriptorOptions o;
    o.method = "proca";
    o.proca.model = dir_ / "run";
    o.proca.descriptor = ProcaCodeNamed(kind);
    o.proca.grid = 2;
    return o;
  }
  testing::TempDir dir_;
  std::vector<fs::path> refs_;
};

TEST_F(ProcaDescriptorTest, FullAndCompactAreDeterministicNormalisedAndFindEachImageFirst) {
  for (const std::string kind : {"full", "compact"}) {
    SCOPED_TRACE(kind);
    std::vector<std::vector<float>> descriptors;
    const auto d = TrainGlobalDescriptor(Options(kind), refs_, &descriptors);
    EXPECT_EQ(d->Method(), "proca");
    // full: 64 channels x 48 x 48 (the cpu profile's 64 px place input, coded
    // at three times it); compact: the span of 6 references.
    EXPECT_EQ(d->Dimension(), kind == "full" ? 64 * 48 * 48 : 6);
    PlaceIndex index(d->Dimension());
    for (std::size_t i = 0; i < refs_.size(); ++i) {
      const std::vector<float>& v = descriptors[i];
      EXPECT_NEAR(std::sqrt(std::inner_product(v.begin(), v.end(), v.begin(), 0.0)), 1.0, 1e-5);
      EXPECT_EQ(d->Encode(refs_[i]), v);
      index.Add(refs_[i].filename().string(), "", v.data());
    }
    for (std::size_t i = 0; i < refs_.size(); ++i) EXPECT_EQ(index.Search(descriptors[i].data(), 1).front().reference, i);
    d->Save(dir_ / kind);
    EXPECT_EQ(LoadGlobalDescriptor(dir_ / kind)->Encode(refs_[2]), descriptors[2]);
  }
}

// The place code can be computed at another input size than the run was
// trained at (the encoder is convolutional): the index records it and codes
// queries at it; an index from before the option codes at the run's place
// input.
TEST_F(ProcaDescriptorTest, ThePlaceInputSizeIsChosenRecordedAndReloaded) {
  std::vector<std::vector<float>> descriptors;
  DescriptorOptions o = Options("full");
  o.proca.input = 96;
  const auto d = TrainGlobalDescriptor(o, refs_, &descriptors);
  EXPECT_EQ(d->Dimension(), 64 * 24 * 24);
  d->Save(dir_ / "at96");
  const auto loaded = LoadGlobalDescriptor(dir_ / "at96");
  EXPECT_EQ(loaded->Dimension(), 64 * 24 * 24);
  EXPECT_EQ(loaded->Encode(refs_[3]), descriptors[3]);

  // An older descriptor.json without "input".
  std::ifstream in(dir_ / "at96" / "descriptor.json");
  nlohmann::json j = nlohmann::json::parse(in);
  in.close();
  j.erase("input");
  std::ofstream(dir_ / "at96" / "descriptor.json") << j.dump();
  EXPECT_EQ(LoadGlobalDescriptor(dir_ / "at96")->Dimension(), 64 * 16 * 16);
  j["input"] = 30;
  std::ofstream(dir_ / "at96" / "descriptor.json") << j.dump();
  EXPECT_THAT([&] { LoadGlobalDescriptor(dir_ / "at96"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("not a multiple of 4")));

  o.proca.input = 8;
  EXPECT_THAT([&] { TrainGlobalDescriptor(o, refs_, &descriptors); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("--proca-input 8 is out of range")));
}

// The references' re-ranking maps kept with the descriptor (--rerank-maps)
// measure the shifts the images give, travel with a saved index, and the
// query's map is taken from its own encoding once re-ranking has begun.
TEST_F(ProcaDescriptorTest, KeptRerankMapsMeasureWhatTheImagesGiveAndTravelWithTheIndex) {
  std::vector<std::vector<float>> out;
  DescriptorOptions o = Options("compact");
  const auto computed = TrainGlobalDescriptor(o, refs_, &out);
  o.proca.rerank_maps = true;
  const auto kept = TrainGlobalDescriptor(o, refs_, &out);
  EXPECT_FALSE(computed->KeepsRerankMaps());
  EXPECT_TRUE(kept->KeepsRerankMaps());
  std::vector<ShiftCandidate> candidates;
  for (std::size_t i = 1; i < refs_.size(); ++i) candidates.push_back({refs_[i], static_cast<std::ptrdiff_t>(i)});
  const std::vector<ViewShift> want = computed->ViewShifts(refs_[0], candidates);
  const std::vector<ViewShift> got = kept->ViewShifts(refs_[0], candidates);
  ASSERT_EQ(got.size(), candidates.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(got[i].correlation, want[i].correlation, 2e-3) << i;  // half precision
    EXPECT_NEAR(got[i].shift, want[i].shift, 0.02) << i;
  }
  // The query encoded first, then its shifts: the same numbers.
  kept->Encode(refs_[0]);
  const std::vector<ViewShift> again = kept->ViewShifts(refs_[0], candidates);
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(again[i].correlation, got[i].correlation) << i;

  kept->Save(dir_ / "kept");
  ASSERT_TRUE(fs::exists(dir_ / "kept" / "rerank-maps.f16"));
  const auto loaded = LoadGlobalDescriptor(dir_ / "kept");
  EXPECT_TRUE(loaded->KeepsRerankMaps());
  const std::vector<ViewShift> reloaded = loaded->ViewShifts(refs_[0], candidates);
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(reloaded[i].correlation, got[i].correlation) << i;
  // A row past the references is an error naming the file, not a read past its end.
  EXPECT_THAT([&] { loaded->ViewShifts(refs_[0], {{refs_[1], 99}}); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("rerank-maps.f16: has 6 re-ranking maps, row 99")));
  // A truncated store is refused when the index is loaded.
  fs::resize_file(dir_ / "kept" / "rerank-maps.f16", fs::file_size(dir_ / "kept" / "rerank-maps.f16") - 3);
  EXPECT_THAT([&] { LoadGlobalDescriptor(dir_ / "kept"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("truncated or corrupted")));
}

// An image in memory codes as its file does (the same RGB), and its map,
// handed over explicitly instead of kept by the descriptor, measures the
// same shifts.
TEST_F(ProcaDescriptorTest, AnImageInMemoryCodesAndAlignsAsItsFile) {
  std::vector<std::vector<float>> out;
  const auto d = TrainGlobalDescriptor(Options("compact"), refs_, &out);
  const ColorImage pixels = ReadColorImage(refs_[0]);
  std::vector<float> columns;
  EXPECT_EQ(d->Encode(pixels, &columns), out[0]);
  EXPECT_EQ(d->Encode(pixels), out[0]);
  std::vector<ShiftCandidate> candidates;
  for (std::size_t i = 1; i < refs_.size(); ++i) candidates.push_back({refs_[i], static_cast<std::ptrdiff_t>(i)});
  const std::vector<ViewShift> want = d->ViewShifts(refs_[0], candidates);
  const std::vector<ViewShift> got = d->ViewShifts(columns, candidates);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].correlation, want[i].correlation) << i;
    EXPECT_EQ(got[i].shift, want[i].shift) << i;
  }
  EXPECT_THAT([&] { d->ViewShifts(std::vector<float>(3), candidates); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("not this index's Encode")));
  ColorImage cut = pixels;
  cut.rgb.pop_back();
  EXPECT_THAT([&] { d->Encode(cut); }, ::testing::ThrowsMessage<InputError>(HasSubstr("bytes, not")));
}

TEST(ProcaDescriptorDefaultsTest, TheDefaultTestInputIsThreeTimesThePlaceInput) {
  ProcaModelSpec cpu;
  cpu.profile = ProcaProfileByName("cpu");
  cpu.place_input_size = 128;
  EXPECT_EQ(DefaultPlaceTestInput(cpu), 384);  // 512 x 384 synthetic and 1024 x 768 CMU images alike
  cpu.place_input_size = 0;                    // trained at the 64 px crops (Nordland's 64 x 32 frames)
  EXPECT_EQ(DefaultPlaceTestInput(cpu), 192);  // upsampled: measured better than 64 (README)
  cpu.place_head_channels = 4;
  EXPECT_EQ(DefaultPlaceTestInput(cpu), 64);   // a place head's output stays as trained
  ProcaModelSpec paper;
  paper.profile = ProcaProfileByName("paper");
  EXPECT_EQ(DefaultPlaceTestInput(paper), 216);  // the paper tests at its crop size
}

TEST_F(ProcaDescriptorTest, AnotherModelOrNoModelIsRefused) {
  std::vector<std::vector<float>> out;
  DescriptorOptions o = Options("compact");
  TrainGlobalDescriptor(o, refs_, &out)->Save(dir_ / "saved");
  // Training on changes the checkpoint the descriptor was built with.
  ProcaTrainOptions t;
  t.data = dir_ / "data";
  t.out = dir_ / "run";
  t.iterations = 4;
  t.grid_every = 0;
  t.keep_checkpoints = 1;
  t.resume = true;
  TrainProca(t);
  EXPECT_THAT([&] { LoadGlobalDescriptor(dir_ / "saved"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("checkpoint it was built with is gone")));
  o.proca.model.clear();
  EXPECT_THAT([&] { TrainGlobalDescriptor(o, refs_, &out); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("needs --model")));
}

// A snapshot ensemble: the newest checkpoints' normalised codes side by
// side, each scaled by 1/sqrt(K); recorded with the index and checked on load.
TEST(ProcaSnapshotDescriptorTest, SnapshotsAreTheRunsNewestCheckpointsSideBySide) {
  testing::TempDir dir;
  ProcaTrainOptions t = ShortRun(dir.path());
  t.checkpoint_every = 1;  // checkpoints at iterations 1, 2 and 3
  TrainProca(t);
  const fs::path image = dir / "data" / "summer" / "frame0.png";
  const std::vector<fs::path> refs = {image, dir / "data" / "winter" / "frame1.png"};
  const auto options = [&](const fs::path& model, int snapshots) {
    DescriptorOptions o;
    o.method = "proca";
    o.proca.model = model;
    o.proca.descriptor = ProcaCode::kFull;
    o.proca.input = 32;
    o.proca.snapshots = snapshots;
    return o;
  };
  std::vector<std::vector<float>> out;
  const fs::path checkpoints = dir / "run" / "checkpoints";
  const std::vector<float> newest =
      TrainGlobalDescriptor(options(checkpoints / "iter-00000003.pt", 1), refs, &out)->Encode(image);
  const std::vector<float> older =
      TrainGlobalDescriptor(options(checkpoints / "iter-00000002.pt", 1), refs, &out)->Encode(image);
  ASSERT_NE(newest, older);
  const auto ensemble = TrainGlobalDescriptor(options(dir / "run", 2), refs, &out);
  ASSERT_EQ(ensemble->Dimension(), 2 * static_cast<int>(newest.size()));
  const std::vector<float> both = ensemble->Encode(image);
  EXPECT_EQ(both, out[0]);
  for (std::size_t i = 0; i < newest.size(); ++i) {
    ASSERT_NEAR(both[i], newest[i] / std::sqrt(2.f), 1e-6) << i;
    ASSERT_NEAR(both[newest.size() + i], older[i] / std::sqrt(2.f), 1e-6) << i;
  }
  // From a checkpoint file, the snapshots end at it.
  TrainGlobalDescriptor(options(checkpoints / "iter-00000002.pt", 2), refs, &out);
  EXPECT_THAT([&] { TrainGlobalDescriptor(options(checkpoints / "iter-00000001.pt", 2), refs, &out); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("needs that many checkpoints")));
  EXPECT_THAT([&] { TrainGlobalDescriptor(options(dir / "run", 4), refs, &out); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("the run has 3")));

  ensemble->Save(dir / "saved");
  EXPECT_EQ(LoadGlobalDescriptor(dir / "saved")->Encode(image), both);
  // Indexes from before --proca-ensemble named the members older_snapshots.
  {
    std::ifstream in(dir / "saved" / "descriptor.json");
    nlohmann::json j = nlohmann::json::parse(in);
    j["older_snapshots"] = j.at("more_checkpoints");
    j.erase("more_checkpoints");
    std::ofstream(dir / "saved" / "descriptor.json") << j.dump(2);
  }
  EXPECT_EQ(LoadGlobalDescriptor(dir / "saved")->Encode(image), both);
  fs::remove(checkpoints / "iter-00000002.pt");
  EXPECT_THAT([&] { LoadGlobalDescriptor(dir / "saved"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("iter-00000002.pt")));
}

// An ensemble of runs: another run's newest code (and its place map, for
// re-ranking) beside --model's, as the snapshots are; recorded with the
// index; a run of another variant refused.
TEST(ProcaEnsembleDescriptorTest, AnotherRunsCodeAndMapSitBesideTheModelsAndAnotherVariantIsRefused) {
  testing::TempDir dir;
  ProcaTrainOptions t = ShortRun(dir.path());
  TrainProca(t);
  t.out = dir / "other-seed";
  t.seed = 2;
  TrainProca(t);
  t.out = dir / "other-variant";
  t.variant = "all";
  TrainProca(t);
  const fs::path image = dir / "data" / "summer" / "frame0.png";
  const std::vector<fs::path> refs = {image, dir / "data" / "winter" / "frame1.png"};
  const auto options = [&](const fs::path& model, std::vector<fs::path> ensemble) {
    DescriptorOptions o;
    o.method = "proca";
    o.proca.model = model;
    o.proca.descriptor = ProcaCode::kFull;
    o.proca.input = 32;
    o.proca.ensemble = std::move(ensemble);
    return o;
  };
  std::vector<std::vector<float>> out;
  const std::vector<float> first = TrainGlobalDescriptor(options(dir / "run", {}), refs, &out)->Encode(image);
  const std::vector<float> second = TrainGlobalDescriptor(options(dir / "other-seed", {}), refs, &out)->Encode(image);
  ASSERT_NE(first, second);
  const auto ensemble = TrainGlobalDescriptor(options(dir / "run", {dir / "other-seed"}), refs, &out);
  const std::vector<float> both = ensemble->Encode(image);
  ASSERT_EQ(both.size(), 2 * first.size());
  EXPECT_EQ(both, out[0]);
  for (std::size_t i = 0; i < first.size(); ++i) {
    ASSERT_NEAR(both[i], first[i] / std::sqrt(2.f), 1e-6) << i;
    ASSERT_NEAR(both[first.size() + i], second[i] / std::sqrt(2.f), 1e-6) << i;
  }
  ensemble->Save(dir / "saved");
  EXPECT_EQ(LoadGlobalDescriptor(dir / "saved")->Encode(image), both);

  // Re-ranking aligns every member's place map: at the shift the pair
  // finds, its correlation is the mean of the members' there, so it is at
  // most the mean of their own best ones, and it is not the model's alone.
  // An index from before recorded no rerank_members and re-ranks with the
  // model's map alone, as it was built.
  const std::vector<ShiftCandidate> candidate = {{refs[1], 1}};
  const auto correlation = [&](const fs::path& model, std::vector<fs::path> ensemble) {
    DescriptorOptions o = options(model, std::move(ensemble));
    o.proca.rerank_maps = true;
    return TrainGlobalDescriptor(o, refs, &out)->ViewShifts(image, candidate).front().correlation;
  };
  const double a = correlation(dir / "run", {}), b = correlation(dir / "other-seed", {});
  DescriptorOptions with_maps = options(dir / "run", {dir / "other-seed"});
  with_maps.proca.rerank_maps = true;
  TrainGlobalDescriptor(with_maps, refs, &out)->Save(dir / "with-maps");
  const double pair = LoadGlobalDescriptor(dir / "with-maps")->ViewShifts(image, candidate).front().correlation;
  EXPECT_LE(pair, (a + b) / 2 + 1e-6);
  EXPECT_GT(std::abs(pair - a), 1e-4);
  nlohmann::json old;
  std::ifstream(dir / "with-maps" / "descriptor.json") >> old;
  EXPECT_EQ(old["rerank_members"], 2);
  // An index from before: its maps file holds the model's columns alone.
  DescriptorOptions model_maps = options(dir / "run", {});
  model_maps.proca.rerank_maps = true;
  TrainGlobalDescriptor(model_maps, refs, &out)->Save(dir / "model-maps");
  old.erase("rerank_members");
  std::ofstream(dir / "with-maps" / "descriptor.json") << old.dump(2);
  fs::copy_file(dir / "model-maps" / "rerank-maps.f16", dir / "with-maps" / "rerank-maps.f16",
                fs::copy_options::overwrite_existing);
  EXPECT_NEAR(LoadGlobalDescriptor(dir / "with-maps")->ViewShifts(image, candidate).front().correlation, a, 1e-6);

  EXPECT_THAT([&] { TrainGlobalDescriptor(options(dir / "run", {dir / "other-variant"}), refs, &out); },
              ::testing::ThrowsMessage<InputError>(
                  HasSubstr((dir / "other-variant").string() + ": --proca-ensemble needs runs of the model")));
}

// With place labels the run learns a place head; compact is then its
// output as trained (4 channels x 16 x 16: a head run codes at its place
// input, the cpu profile's 64 px crop size here), no PCA.
TEST(ProcaHeadDescriptorTest, CompactIsTheLearnedHeadWhenTheRunHasOne) {
  testing::TempDir dir;
  ProcaTrainOptions t = ShortRun(dir.path());
  t.labels.aligned_frames = 0;
  t.place_rule.frames = 0;
  t.place.head_channels = 4;
  const ProcaTrainSummary s = TrainProca(t);
  EXPECT_EQ(s.place_source, "aligned frames");
  std::vector<fs::path> refs;
  for (int i = 0; i < 6; ++i) refs.push_back(dir / "data" / "summer" / ("frame" + std::to_string(i) + ".png"));
  DescriptorOptions o;
  o.method = "proca";
  o.proca.model = dir / "run";
  std::vector<std::vector<float>> descriptors;
  const auto d = TrainGlobalDescriptor(o, refs, &descriptors);
  EXPECT_EQ(d->Dimension(), 4 * 16 * 16);
  // The references went through the network in one batch, a query goes
  // alone: the head's GEMM rounds the last bit differently.
  const auto near = [](const std::vector<float>& a, const std::vector<float>& b) {
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) ASSERT_NEAR(a[k], b[k], 1e-6) << k;
  };
  for (std::size_t i = 0; i < refs.size(); ++i) {
    const std::vector<float>& v = descriptors[i];
    EXPECT_NEAR(std::sqrt(std::inner_product(v.begin(), v.end(), v.begin(), 0.0)), 1.0, 1e-5);
    near(d->Encode(refs[i]), v);
  }
  d->Save(dir / "saved");
  EXPECT_FALSE(fs::exists(dir / "saved" / "pca-projection.f32"));
  near(LoadGlobalDescriptor(dir / "saved")->Encode(refs[3]), descriptors[3]);
}

}  // namespace
}  // namespace proca
