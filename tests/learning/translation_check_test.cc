#include "learning/translation_check.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/input_error.h"
#include "learning/place_encoder.h"
#include "learning/proca_training.h"
#include "learning/training_fixture.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

using ::testing::HasSubstr;

// A size x size image whose pixel is f(x, y) -> {r, g, b}.
template <typename F>
RgbImage Make(int size, F f) {
  RgbImage im;
  im.size = size;
  im.rgb.resize(static_cast<std::size_t>(size) * size * 3);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const std::array<int, 3> c = f(x, y);
      for (int k = 0; k < 3; ++k) im.rgb[3 * (y * size + x) + k] = static_cast<std::uint8_t>(c[k]);
    }
  }
  return im;
}

TEST(TranslationCheckTest, ColourClassifierNamesTheTint) {
  const RgbImage flat = Make(8, [](int, int) { return std::array<int, 3>{51, 102, 255}; });
  const ColourSignature s = ColourSignatureOf(flat);
  EXPECT_NEAR(s[0], 0.2, 1e-12);
  EXPECT_NEAR(s[2], 1.0, 1e-12);
  EXPECT_NEAR(s[3], 0.0, 1e-6);  // sum-of-squares rounding
  // Three domains: warm, cold and dark versions of noisy scenes.
  std::vector<std::vector<ColourSignature>> domains(3);
  const auto scene = [](int domain, int seed) {
    return Make(16, [=](int x, int y) {
      const int v = (x * 37 + y * 91 + seed * 53) % 64;
      if (domain == 0) return std::array<int, 3>{150 + v, 100 + v, 60 + v / 2};
      if (domain == 1) return std::array<int, 3>{60 + v / 2, 100 + v, 150 + v};
      return std::array<int, 3>{20 + v / 3, 20 + v / 3, 25 + v / 3};
    });
  };
  for (int d = 0; d < 3; ++d) {
    for (int i = 0; i < 5; ++i) domains[d].push_back(ColourSignatureOf(scene(d, i)));
  }
  const WeatherClassifier classifier(domains);
  EXPECT_EQ(classifier.Domains(), 3);
  for (int d = 0; d < 3; ++d) EXPECT_EQ(classifier.Classify(ColourSignatureOf(scene(d, 11))), d);
  EXPECT_THROW(WeatherClassifier({{}, {s}}), InputError);
}

TEST(TranslationCheckTest, StructureIgnoresTheTintButNotTheScene) {
  const auto pattern = [](int shift, int gain, int offset) {
    return Make(32, [=](int x, int y) {
      const int v = ((x + shift) / 4 + y / 6) % 2 ? 120 : 40;
      return std::array<int, 3>{v * gain / 2 + offset, v * gain / 2, v * gain / 2 + offset / 2};
    });
  };
  const std::vector<float> a = StructureOf(pattern(0, 2, 0));
  EXPECT_NEAR(StructureCorrelation(a, a), 1.0, 1e-5);
  EXPECT_GT(StructureCorrelation(a, StructureOf(pattern(0, 3, 30))), 0.99);  // brighter, tinted
  EXPECT_LT(StructureCorrelation(a, StructureOf(pattern(2, 2, 0))), 0.5);    // the pattern moved
  const std::vector<float> flat = StructureOf(Make(32, [](int, int) { return std::array<int, 3>{9, 9, 9}; }));
  EXPECT_EQ(StructureCorrelation(a, flat), 0.0);
  EXPECT_THROW(StructureCorrelation(a, std::vector<float>(3)), InputError);
}

ProcaTrainOptions TinyRun(const std::filesystem::path& data, const std::filesystem::path& out,
                          const std::string& variant) {
  ProcaTrainOptions o;
  o.data = data;
  o.out = out;
  o.variant = variant;
  o.iterations = 2;
  o.checkpoint_every = 2;
  o.grid_every = 0;
  return o;
}

TEST(TranslationCheckTest, ScoresATrainedRunAndWritesItsSheet) {
  proca::testing::TempDir dir;
  proca::testing::WriteProcaLayout(dir / "data", 4);
  TrainProca(TinyRun(dir / "data", dir / "run", "full"));

  const auto encoder = PlaceEncoder::Load(dir / "run");
  const RgbImage x = encoder->Prepare(dir / "data" / "CMU_urban" / "trainA" / "img0.png");
  const RgbImage y = encoder->Prepare(dir / "data" / "CMU_urban" / "trainBO" / "img1.png");
  const std::vector<RgbImage> t = encoder->Translate({x, y}, {y, x}, {1, 0});
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].size, encoder->Spec().profile.crop_size);
  EXPECT_EQ(t[0].rgb.size(), x.rgb.size());
  EXPECT_EQ(encoder->Translate({x}, {y}, {1})[0].rgb, t[0].rgb);  // eval mode: no sampling, no batch effects
  EXPECT_THROW(encoder->Translate({x}, {y}, {7}), InputError);
  EXPECT_THROW(encoder->EncodeAppearance({x}, 7), InputError);

  TranslationCheckOptions o;
  o.model = dir / "run";
  o.data = dir / "data";
  o.pairs = 10;
  o.sheet = dir / "sheet.png";
  o.sheet_rows = 3;
  const TranslationCheck c = CheckTranslations(o);
  EXPECT_EQ(c.pairs, 10);
  EXPECT_EQ(c.domains, 3);
  for (double v : {c.weather_of_real, c.weather_of_inputs, c.translated.weather, c.translated.scene,
                   c.reconstructed.weather, c.reconstructed.scene}) {
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 1.0);
  }
  const cv::Mat sheet = cv::imread(o.sheet.string());
  EXPECT_EQ(sheet.cols, 4 * 128);
  EXPECT_EQ(sheet.rows, 3 * 128);
  EXPECT_EQ(CheckTranslations(o).translated.weather, c.translated.weather);  // the pair draw is seeded
}

TEST(TranslationCheckTest, RefusesAnUntranslatingVariantAndOtherDomains) {
  proca::testing::TempDir dir;
  proca::testing::WriteProcaLayout(dir / "data", 3);
  proca::testing::WriteDomainFolders(dir / "seasons", 3);
  TrainProca(TinyRun(dir / "data", dir / "all", "all"));
  TrainProca(TinyRun(dir / "seasons", dir / "seasons-run", "full"));
  TranslationCheckOptions o;
  o.data = dir / "data";
  o.model = dir / "all";
  EXPECT_THAT([&] { CheckTranslations(o); }, ::testing::ThrowsMessage<InputError>(HasSubstr("does not translate")));
  o.model = dir / "seasons-run";  // a run checked on other domains
  EXPECT_THAT([&] { CheckTranslations(o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("are not the run's (summer,winter)")));
}

}  // namespace
}  // namespace proca
