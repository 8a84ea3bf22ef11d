#include "learning/proca_trainer.h"

#include <cmath>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "dataset/cmu_dataset.h"
#include "learning/checkpoint_archive.h"
#include "learning/place_encoder.h"
#include "learning/proca_training.h"
#include "learning/training_fixture.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

using ::testing::HasSubstr;

// A profile small enough for many steps in a test.
ProcaModelSpec SmallSpec(const std::string& variant, bool occlusion_labels = true) {
  ProcaModelSpec spec;
  spec.profile = ProcaProfileByName("cpu");
  spec.profile.load_size = 36, spec.profile.crop_size = 32, spec.profile.base_channels = 8;
  spec.variant = variant;
  spec.parts = ProcaPartsOfVariant(variant);
  spec.appearances = {"A", "B", "C"};
  spec.occlusion_labels = occlusion_labels;
  if (!occlusion_labels) spec.parts.occlusion = false;
  return spec;
}

// Two pairs of random images of the given occlusion states.
ProcaBatch RandomBatch(const ProcaModelSpec& spec, bool x_occluded, bool y_occluded, int seed) {
  torch::manual_seed(seed);
  const int s = spec.profile.crop_size, n = 2;
  ProcaBatch b;
  b.x = torch::rand({n, 3, s, s}) * 2 - 1;
  b.y = torch::rand({n, 3, s, s}) * 2 - 1;
  b.x_appearance = torch::tensor({0, 1}, torch::kInt64);
  b.y_appearance = torch::tensor({2, 0}, torch::kInt64);
  b.x_domain = torch::nn::functional::one_hot(b.x_appearance, 3).to(torch::kFloat32);
  b.y_domain = torch::nn::functional::one_hot(b.y_appearance, 3).to(torch::kFloat32);
  b.x_occluded = torch::full({n}, x_occluded ? 1.f : 0.f);
  b.y_occluded = torch::full({n}, y_occluded ? 1.f : 0.f);
  const int labelled = spec.occlusion_labels ? 2 : 1;
  b.x_place_class = labelled * b.x_appearance + (spec.occlusion_labels && x_occluded ? 1 : 0);
  b.y_place_class = labelled * b.y_appearance + (spec.occlusion_labels && y_occluded ? 1 : 0);
  return b;
}

struct PairType {
  const char* name;
  bool x_occluded, y_occluded;
};
constexpr PairType kPairTypes[] = {
    {"clean/clean", false, false},
    {"clean/occluded", false, true},
    {"occluded/clean", true, false},
    {"occluded/occluded", true, true},
};

// Every term of every variant is finite and >= 0 on every pair type (the
// authors' code crashes on any pair with an occluded image), and the
// geometry terms act only where the paper's assumption holds.
TEST(ProcaTrainerTest, EveryLossFiniteOnEveryPairTypeAndVariant) {
  for (const char* variant : {"full", "A", "O", "all"}) {
    ProcaTrainer trainer(SmallSpec(variant), {}, {});
    for (const PairType& t : kPairTypes) {
      SCOPED_TRACE(std::string(variant) + " " + t.name);
      const std::map<std::string, double> l = trainer.Step(RandomBatch(trainer.Spec(), t.x_occluded, t.y_occluded, 1));
      EXPECT_TRUE(l.count("self_reconstruction"));
      for (const auto& [name, value] : l) {
        EXPECT_TRUE(std::isfinite(value)) << name;
        EXPECT_GE(value, 0) << name;
      }
      const ProcaParts parts = ProcaPartsOfVariant(variant);
      EXPECT_EQ(l.count("cross_cycle"), parts.translation ? 1u : 0u);
      EXPECT_EQ(l.count("kl"), parts.appearance ? 1u : 0u);
      EXPECT_EQ(l.count("occlusion_adversarial"), parts.occlusion ? 1u : 0u);
      if (parts.geometry) {
        if (t.x_occluded && t.y_occluded) {
          EXPECT_EQ(l.at("geometry"), 0.0);
        } else {
          EXPECT_GT(l.at("geometry"), 0.0);
        }
        EXPECT_EQ(l.at("cross_cycle_geometry") > 0, !t.x_occluded && !t.y_occluded);
      }
    }
  }
}

TEST(ProcaTrainerTest, DataWithoutOcclusionLabelsTrains) {
  ProcaTrainer trainer(SmallSpec("full", /*occlusion_labels=*/false), {}, {});
  EXPECT_FALSE(trainer.Networks().occlusion);
  const std::map<std::string, double> l = trainer.Step(RandomBatch(trainer.Spec(), false, false, 2));
  EXPECT_GT(l.at("geometry"), 0.0);
  EXPECT_EQ(l.count("occlusion_adversarial"), 0u);
}

// A recoloured sample: the region of the seed pixel's colour takes the new
// colour, a region of a far colour keeps its own.
TEST(ProcaTrainerTest, RecolouringRepaintsTheSeedsColourRegionOnly) {
  testing::TempDir dir;
  testing::WriteProcaLayout(dir.path());
  const TrainingSet set = LoadTrainingSet(dir.path());
  const ProcaModelSpec spec = SmallSpec("all");
  const int load = spec.profile.load_size;
  // Left half green, right half grey.
  RgbImage img;
  img.size = load;
  for (int y = 0; y < load; ++y) {
    for (int x = 0; x < load; ++x) {
      const bool left = x < load / 2;
      img.rgb.push_back(left ? 51 : 128), img.rgb.push_back(left ? 204 : 128), img.rgb.push_back(left ? 51 : 128);
    }
  }
  const std::vector<std::vector<RgbImage>> images(set.domains.size(), std::vector<RgbImage>(1, img));
  PlaceBatch places;
  places.samples.resize(2);
  RegionRecolour& r = places.samples[1].recolour;
  r.on = true;
  r.seed_x = 0.1f, r.seed_y = 0.5f;  // on the green half
  r.colour[0] = 0.9f, r.colour[1] = 0.9f, r.colour[2] = 0.95f;
  r.width = 0.2f;
  places.relation.assign(4, 0);
  const ProcaBatch b = MakeBatch(spec, set, images, {TrainingPair{}}, places);
  const torch::Tensor plain = b.places[0], repainted = b.places[1];
  const int c = spec.profile.crop_size;
  // Green and grey in [-1, 1]: (-0.6, 0.6, -0.6) and (0.004, 0.004, 0.004).
  EXPECT_NEAR(plain[0][c / 2][2].item<float>(), -0.6f, 0.01f);
  for (int ch = 0; ch < 3; ++ch) {
    EXPECT_NEAR(repainted[ch][c / 2][2].item<float>(), r.colour[ch], 1e-4f) << ch;
    EXPECT_NEAR(repainted[ch][c / 2][c - 3].item<float>(), plain[ch][c / 2][c - 3].item<float>(), 1e-4f) << ch;
  }
}

// A fixed pair of images, 100 steps: the self-reconstruction L1 at least
// halves. At 10x the default learning rate: at 1e-4 it falls by only a
// fifth in 100 steps (0.73 -> 0.58, measured), too slow for a test.
TEST(ProcaTrainerTest, OverfitsAFixedPair) {
  testing::TempDir dir;
  testing::WriteProcaLayout(dir.path());
  const TrainingSet set = LoadTrainingSet(dir.path());
  const ProcaModelSpec spec = SmallSpec("full");
  const auto images = ReadTrainingImages(set, spec.profile.load_size);
  TrainingPair pair;
  pair.x.domain = 0;  // A, clean
  pair.y.domain = 3;  // B, occluded
  ASSERT_TRUE(set.domains[3].occluded);
  torch::manual_seed(4);
  ProcaOptimiser fast;
  fast.lr = 1e-3;
  ProcaTrainer trainer(spec, {}, fast);
  const ProcaBatch batch = MakeBatch(spec, set, images, {pair});
  double first = 0, last = 0;
  for (int i = 0; i < 100; ++i) {
    const double l = trainer.Step(batch).at("self_reconstruction");
    if (i == 0) first = l;
    if (i >= 95) last += l / 5;
  }
  EXPECT_LT(last, 0.5 * first) << "first " << first << " last " << last;
}

ProcaTrainOptions RunOptions(const std::filesystem::path& data, const std::filesystem::path& out, int iters) {
  ProcaTrainOptions o;
  o.data = data;
  o.out = out;
  o.profile = "cpu";
  o.iterations = iters;
  o.checkpoint_every = 10;
  o.grid_every = 10;
  o.seed = 5;
  return o;
}

// Every parameter of every network in a checkpoint.
std::map<std::string, torch::Tensor> Weights(const std::filesystem::path& checkpoint) {
  torch::serialize::InputArchive archive;
  const CheckpointHeader h = OpenCheckpoint(checkpoint, &archive);
  nets::ProcaNetworks n(h.spec);
  std::map<std::string, torch::Tensor> out;
  for (const auto& [name, m] : n.Named()) {
    torch::serialize::InputArchive sub;
    archive.read("net/" + name, sub);
    m->load(sub);
    for (const auto& p : m->named_parameters()) out[name + "." + p.key()] = p.value().clone();
  }
  return out;
}

TEST(ProcaTrainerTest, TheGradedPlaceTermWantsTheNearerPartnerMoreSimilar) {
  // Image 0 has two partners, 1 nearer than 2, and a negative, 3.
  const torch::Tensor relation = torch::tensor({0.f, 1.f, 1.f, -1.f, 1.f, 0.f, 1.f, -1.f,  //
                                                1.f, 1.f, 0.f, -1.f, -1.f, -1.f, -1.f, 0.f})
                                     .view({4, 4});
  const torch::Tensor target = torch::tensor({0.f, .9f, .3f, 0.f, .9f, 0.f, .4f, 0.f,  //
                                              .3f, .4f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f})
                                   .view({4, 4});
  const auto embedding = [](double near, double far) {
    // Unit vectors at angles 0, near, far and 90 degrees.
    std::vector<float> v;
    for (double deg : {0.0, near, far, 90.0}) {
      v.push_back(static_cast<float>(std::cos(deg * M_PI / 180)));
      v.push_back(static_cast<float>(std::sin(deg * M_PI / 180)));
    }
    return torch::tensor(v).view({4, 2});
  };
  const double ordered = GradedContrastiveLoss(embedding(10, 30), relation, target, 0.1).item<double>();
  const double swapped = GradedContrastiveLoss(embedding(30, 10), relation, target, 0.1).item<double>();
  EXPECT_TRUE(std::isfinite(ordered));
  EXPECT_LT(ordered, swapped);
  // A pair in between (relation 0) with a target is counted as well.
  torch::Tensor between = relation.clone();
  between[0][2] = 0;
  between[2][0] = 0;
  EXPECT_TRUE(std::isfinite(GradedContrastiveLoss(embedding(10, 30), between, target, 0.1).item<double>()));
}

TEST(ProcaTrainingTest, LearningRatesDecayLinearlyFromTheGivenIteration) {
  ProcaOptimiser o;
  EXPECT_EQ(LearningRateScale(o, 1, 100), 1.0);
  EXPECT_EQ(LearningRateScale(o, 100, 100), 1.0);  // 0: constant
  o.lr_decay_start = 60;
  EXPECT_EQ(LearningRateScale(o, 60, 100), 1.0);
  EXPECT_NEAR(LearningRateScale(o, 61, 100), 1 - 1 / 41.0, 1e-12);
  EXPECT_NEAR(LearningRateScale(o, 100, 100), 1 / 41.0, 1e-12);  // never 0: the last step still learns
  EXPECT_EQ(LearningRateScale(o, 50, 55), 1.0);  // a run that stops before the decay
  ProcaTrainOptions negative;
  negative.optimiser.lr_decay_start = -1;
  try {
    TrainProca(negative);
    ADD_FAILURE() << "a negative --lr-decay-start was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--lr-decay-start"));
  }
}

TEST(ProcaTrainingTest, ResumeContinuesExactly) {
  testing::TempDir dir;
  testing::WriteProcaLayout(dir / "data");
  // With place poses, so that the contrastive place batches resume too.
  std::ofstream(dir / "data" / kTrainingPosesFile)
      << "img0.png 1 0 0 0 0 0 0\nimg1.png 1 0 0 0 20 0 0\nimg2.png 1 0 0 0 40 0 0\n";
  // With a rate decay that begins after the interruption, so that the
  // resumed iterations must take their rates from the iteration number.
  const auto options = [&](const char* out, int iterations) {
    ProcaTrainOptions o = RunOptions(dir / "data", dir / out, iterations);
    o.variant = "full";  // every network resumes (with labels the default would be "all")
    o.optimiser.lr_decay_start = 12;
    return o;
  };
  const ProcaTrainSummary first = TrainProca(options("straight", 20));
  EXPECT_THAT(first.place_source, HasSubstr(kTrainingPosesFile));
  TrainProca(options("resumed", 10));
  ProcaTrainOptions again = options("resumed", 20);
  again.resume = true;
  const ProcaTrainSummary s = TrainProca(again);
  EXPECT_EQ(s.first_iteration, 10);

  const auto a = Weights(dir / "straight" / "checkpoints" / "iter-00000020.pt");
  const auto b = Weights(dir / "resumed" / "checkpoints" / "iter-00000020.pt");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 50u);
  for (const auto& [name, t] : a) EXPECT_TRUE(torch::equal(t, b.at(name))) << name;

  // The loss log holds each iteration once, and the grids were written.
  std::ifstream log(dir / "resumed" / "losses.jsonl");
  int lines = 0;
  for (std::string line; std::getline(log, line);) {
    ++lines;
    EXPECT_THAT(line, HasSubstr("\"place_contrastive\""));
    EXPECT_THAT(line, HasSubstr("\"seconds\""));
  }
  EXPECT_EQ(lines, 20);
  EXPECT_TRUE(std::filesystem::exists(dir / "resumed" / "grids" / "iter-00000020.png"));
}

TEST(ProcaTrainingTest, MismatchedAndBrokenCheckpointsAreRefused) {
  testing::TempDir dir;
  testing::WriteProcaLayout(dir / "data");
  TrainProca(RunOptions(dir / "data", dir / "run", 2));

  ProcaTrainOptions again = RunOptions(dir / "data", dir / "run", 4);
  try {
    TrainProca(again);
    ADD_FAILURE() << "an existing run was overwritten";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--resume"));
  }
  again.resume = true;
  again.variant = "A";
  try {
    TrainProca(again);
    ADD_FAILURE() << "a checkpoint of another variant was loaded";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("does not match"));
    EXPECT_THAT(e.what(), HasSubstr("variant"));
  }

  const std::filesystem::path ckpt = LatestCheckpoint(dir / "run");
  EXPECT_EQ(ZipCrcProblem(ckpt), "");  // every member of a whole torch archive passes its CRC
  // One flipped byte in the weights (torch's reader checks no CRC): the checksum beside it catches it.
  {
    std::fstream f(ckpt, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(std::filesystem::file_size(ckpt) / 2));
    const char c = static_cast<char>(f.peek());
    f.seekp(static_cast<std::streamoff>(std::filesystem::file_size(ckpt) / 2));
    f.put(static_cast<char>(c ^ 0x10));
  }
  try {
    PlaceEncoder::Load(dir / "run");
    ADD_FAILURE() << "a corrupted checkpoint was loaded";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(ckpt.string() + ": checkpoint is corrupted"));
  }
  // Weights that are not finite are named.
  torch::nn::Linear linear(2, 2);
  torch::NoGradGuard no_grad;
  linear->weight[0][1] = std::nan("");
  EXPECT_THAT([&] { CheckFiniteWeights(*linear, "net/x"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("net/x holds weights that are not finite")));

  // Without its checksum file (a checkpoint from before them, or one lost
  // or emptied) the archive's own CRCs still catch the flipped byte.
  std::ofstream(ChecksumFile(ckpt)).close();
  try {
    PlaceEncoder::Load(dir / "run");
    ADD_FAILURE() << "a corrupted checkpoint with an empty checksum file was loaded";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("fails its CRC"));
  }
  std::filesystem::remove(ChecksumFile(ckpt));
  try {
    PlaceEncoder::Load(dir / "run");
    ADD_FAILURE() << "a corrupted checkpoint without a checksum file was loaded";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(ckpt.string() + ": checkpoint is corrupted (member "));
  }
  std::filesystem::resize_file(ckpt, std::filesystem::file_size(ckpt) / 2);
  try {
    PlaceEncoder::Load(dir / "run");
    ADD_FAILURE() << "a truncated checkpoint was loaded";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("checkpoint is corrupted (no zip directory"));
  }
}

TEST(PlaceEncoderTest, EncodesDeterministicallyAtThePlaceCodeSize) {
  testing::TempDir dir;
  testing::WriteDomainFolders(dir / "data");
  ProcaTrainOptions o = RunOptions(dir / "data", dir / "run", 3);
  TrainProca(o);
  const auto encoder = PlaceEncoder::Load(dir / "run");
  EXPECT_EQ(encoder->Spec().appearances, (std::vector<std::string>{"summer", "winter"}));
  EXPECT_FALSE(encoder->Spec().parts.occlusion);
  const RgbImage img = encoder->PreparePlace(dir / "data" / "summer" / "frame0.png");
  EXPECT_EQ(img.size, 64);  // without place labels the place input is the crop size
  const auto codes = encoder->Encode({img, img});
  ASSERT_EQ(codes.size(), 2u);
  EXPECT_EQ(codes[0].size(), static_cast<std::size_t>(encoder->Channels() * encoder->Size() * encoder->Size()));
  EXPECT_EQ(codes[0], codes[1]);
  EXPECT_EQ(codes[0], encoder->Encode({img})[0]);
  EXPECT_EQ(encoder->EncodeAppearance({img}, 1)[0].size(), 8u);
  EXPECT_TRUE(encoder->EncodeOcclusion({img})[0].empty());  // no occlusion labels, no occlusion encoder
}

TEST(PlaceEncoderTest, TheDefaultPlaceInputNeverUpsamples) {
  const ProcaProfile cpu = ProcaProfileByName("cpu"), paper = ProcaProfileByName("paper");
  EXPECT_EQ(DefaultPlaceInput(cpu, 384), 128);  // CMU-Seasons-like images
  EXPECT_EQ(DefaultPlaceInput(cpu, 0), 128);    // size unknown
  EXPECT_EQ(DefaultPlaceInput(cpu, 102), 100);  // a multiple of 4 within the image
  EXPECT_EQ(DefaultPlaceInput(cpu, 32), 64);    // Nordland's 64 x 32: the crop size
  EXPECT_EQ(DefaultPlaceInput(paper, 768), 216);
}

// No --variant: "all" with place labels, PROCA ("full") with the paper's
// losses; a resumed run continues its checkpoint's variant.
TEST(ProcaRunTest, TheDefaultVariantFollowsTheSupervisionAndAResumeKeepsItsOwn) {
  testing::TempDir dir;
  testing::WriteDomainFolders(dir / "data", 6);
  ProcaTrainOptions o = RunOptions(dir / "data", dir / "paper", 1);
  EXPECT_EQ(TrainProca(o).variant, "full");
  o.out = dir / "labelled";
  o.labels.aligned_frames = 0;
  o.place.places = 2;
  EXPECT_EQ(TrainProca(o).variant, "all");
  EXPECT_EQ(PlaceEncoder::Load(dir / "labelled")->Spec().variant, "all");
  o.out = dir / "older";
  o.variant = "full";
  TrainProca(o);
  o.variant.clear();
  o.iterations = 2;
  o.resume = true;
  EXPECT_EQ(TrainProca(o).variant, "full");
  EXPECT_EQ(PlaceEncoder::Load(dir / "older")->Spec().variant, "full");
}

// The contrastive term's images and the place code as a descriptor can be
// larger than the translation crops: the spec records it, the encoder
// prepares and codes at it, and translation keeps the crop size.
TEST(PlaceEncoderTest, ALargerPlaceInputIsTrainedRecordedAndUsed) {
  testing::TempDir dir;
  testing::WriteDomainFolders(dir / "data", 6);
  ProcaTrainOptions o = RunOptions(dir / "data", dir / "run", 2);
  o.variant = "full";  // with labels the default is "all", which does not translate
  o.labels.aligned_frames = 0;
  o.place.places = 2;
  o.place.input_size = 96;
  o.place_mining.share = 0.5;
  TrainProca(o);
  const auto encoder = PlaceEncoder::Load(dir / "run");
  EXPECT_EQ(encoder->Spec().place_input_size, 96);
  EXPECT_EQ(encoder->Spec().PlaceLoad(), 108);  // 72 : 64 as for the crops
  EXPECT_EQ(encoder->Size(), 24);
  const RgbImage place = encoder->PreparePlace(dir / "data" / "summer" / "frame0.png");
  ASSERT_EQ(place.size, 96);
  EXPECT_EQ(encoder->Encode({place})[0].size(), static_cast<std::size_t>(encoder->Channels() * 24 * 24));
  const RgbImage crop = encoder->Prepare(dir / "data" / "summer" / "frame0.png");
  EXPECT_EQ(crop.size, 64);
  EXPECT_EQ(encoder->Translate({crop}, {crop}, {1})[0].size, 64);

  o.out = dir / "bad";
  o.place.input_size = 30;
  try {
    TrainProca(o);
    ADD_FAILURE() << "a place input that is not a multiple of 4 was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--place-input"));
  }
}

}  // namespace
}  // namespace proca
