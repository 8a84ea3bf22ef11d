// Every descriptor method on small textured images the test makes, and on
// the tiny synthetic benchmark (DenseVLAD must beat the thumbnail floor).
#include "retrieval/global_descriptor.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "dataset/cmu_dataset.h"
#include "dataset/color_image.h"
#include "dataset/synth/image_files.h"
#include "dataset/synth/synth.h"
#include "retrieval/place_index.h"
#include "support/temp_dir.h"
#include "support/tiny_benchmark.h"

namespace proca {
namespace {

namespace fs = std::filesystem;

// A random arrangement of soft blobs and stripes: enough structure for SIFT.
void WriteTexturedImage(const fs::path& path, std::uint32_t seed, int w = 160, int h = 120) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> img(static_cast<std::size_t>(w * h), 128);
  for (int b = 0; b < 40; ++b) {
    const double cx = u(rng) * w, cy = u(rng) * h, r = 3 + 12 * u(rng), a = 160 * (u(rng) - 0.5);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const double d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
        img[static_cast<std::size_t>(y * w + x)] += a * std::exp(-d2 / (2 * r * r));
      }
    }
  }
  std::vector<std::uint8_t> rgb;
  for (double v : img) {
    const auto c = static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0));
    rgb.insert(rgb.end(), {c, c, c});
  }
  synth::WriteRgbImage(path, w, h, rgb);
}

double Norm(const std::vector<float>& v) {
  return std::sqrt(std::inner_product(v.begin(), v.end(), v.begin(), 0.0));
}

DescriptorOptions SmallVlad() {
  DescriptorOptions o;
  o.method = "densevlad";
  o.densevlad.words = 16;
  o.densevlad.grid_step = 4;
  return o;
}

class DescriptorMethodTest : public ::testing::TestWithParam<std::string> {};

TEST_P(DescriptorMethodTest, DeterministicNormalisedAndRetrievesItself) {
  testing::TempDir dir;
  std::vector<fs::path> refs;
  for (std::uint32_t i = 0; i < 8; ++i) {
    refs.push_back(dir / ("ref" + std::to_string(i) + ".png"));
    WriteTexturedImage(refs.back(), 100 + i);
  }
  DescriptorOptions o = GetParam() == "tiny" ? DescriptorOptions{} : SmallVlad();
  o.method = GetParam() == "tiny" ? "tiny" : "densevlad";
  if (GetParam() == "densevlad-older") {  // the smoothing and square root before 2026-12-25
    o.densevlad.smoothing_magnif = 0;
    o.densevlad.signed_sqrt = true;
  }
  std::vector<std::vector<float>> descriptors;
  const std::unique_ptr<GlobalDescriptor> d = TrainGlobalDescriptor(o, refs, &descriptors);
  ASSERT_EQ(descriptors.size(), refs.size());
  PlaceIndex index(d->Dimension());
  for (std::size_t i = 0; i < refs.size(); ++i) {
    ASSERT_EQ(static_cast<int>(descriptors[i].size()), d->Dimension());
    EXPECT_NEAR(Norm(descriptors[i]), 1.0, 1e-5);
    // Encoding again gives the very same numbers as training did.
    EXPECT_EQ(d->Encode(refs[i]), descriptors[i]);
    // In memory too: the images are grey, so the file's grey and GrayPixels agree.
    EXPECT_EQ(d->Encode(ReadColorImage(refs[i])), descriptors[i]);
    index.Add(refs[i].filename().string(), "", descriptors[i].data());
  }
  for (std::size_t i = 0; i < refs.size(); ++i) {
    EXPECT_EQ(index.Search(descriptors[i].data(), 1).front().reference, i);
  }
  // Saved and loaded, the method encodes identically.
  d->Save(dir / "saved");
  const std::unique_ptr<GlobalDescriptor> loaded = LoadGlobalDescriptor(dir / "saved");
  EXPECT_EQ(loaded->Method(), o.method);
  EXPECT_EQ(loaded->Encode(refs[3]), descriptors[3]);
}

INSTANTIATE_TEST_SUITE_P(Methods, DescriptorMethodTest, ::testing::Values("tiny", "densevlad", "densevlad-older"),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           std::string n = p.param;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

// The two smoothings differ, and an index keeps the one it was built with.
TEST(GlobalDescriptorTest, DenseVladKeepsItsSmoothingAndNormalisation) {
  testing::TempDir dir;
  std::vector<fs::path> refs;
  for (std::uint32_t i = 0; i < 4; ++i) {
    refs.push_back(dir / ("ref" + std::to_string(i) + ".png"));
    WriteTexturedImage(refs.back(), 30 + i);
  }
  std::vector<std::vector<float>> first, phow;
  DescriptorOptions older = SmallVlad();  // this project's DenseVLAD before 2026-12-25
  older.densevlad.smoothing_magnif = 0;
  older.densevlad.signed_sqrt = true;
  TrainGlobalDescriptor(older, refs, &first)->Save(dir / "first");
  DescriptorOptions o = SmallVlad();
  o.densevlad.smoothing_magnif = 6;
  o.densevlad.signed_sqrt = false;
  TrainGlobalDescriptor(o, refs, &phow)->Save(dir / "phow");
  EXPECT_NE(first[0], phow[0]);
  EXPECT_EQ(LoadGlobalDescriptor(dir / "phow")->Encode(refs[1]), phow[1]);
  EXPECT_EQ(LoadGlobalDescriptor(dir / "first")->Encode(refs[1]), first[1]);
  o.densevlad.smoothing_magnif = -1;
  EXPECT_THAT([&] { TrainGlobalDescriptor(o, refs, &phow); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("--smoothing-magnif")));
}

TEST(GlobalDescriptorTest, BadInputIsNamed) {
  testing::TempDir dir;
  DescriptorOptions o;
  EXPECT_THAT([&] { TrainGlobalDescriptor(o, {}, nullptr); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("no reference images")));
  const fs::path bad = dir.Write("bad.png", "not a png");
  std::vector<std::vector<float>> out;
  o.method = "tiny";
  EXPECT_THAT([&] { TrainGlobalDescriptor(o, {bad}, &out); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("bad.png: cannot read the image")));
  o.method = "netvlad";
  WriteTexturedImage(dir / "ok.png", 1);
  EXPECT_THAT([&] { TrainGlobalDescriptor(o, {dir / "ok.png"}, &out); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("unknown retrieval method 'netvlad'")));
  EXPECT_THAT([&] { LoadGlobalDescriptor(dir / "nowhere"); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("descriptor.json: cannot open")));
  // A corrupted parameter file is refused.
  std::vector<fs::path> refs;
  for (std::uint32_t i = 0; i < 3; ++i) {
    refs.push_back(dir / ("r" + std::to_string(i) + ".png"));
    WriteTexturedImage(refs.back(), 7 + i);
  }
  TrainGlobalDescriptor(SmallVlad(), refs, &out)->Save(dir / "vlad");
  std::fstream f(dir / "vlad/vocabulary.f32", std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(40);
  f.put('\x55');
  f.close();
  EXPECT_THAT([&] { LoadGlobalDescriptor(dir / "vlad"); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("vocabulary.f32: checksum mismatch")));
}

// Recall@1 and @5 of each method on the tiny benchmark's slice 3: positives
// are reference images within 5 m looking within 30 degrees of the query.
TEST(GlobalDescriptorTest, DenseVladBeatsTheThumbnailOnTheTinyBenchmark) {
  testing::TempDir dir;
  const SynthOptions s = testing::TinyBenchmark(dir / "tiny", 3);
  RenderSyntheticBenchmark(s);
  const CmuDataset ds = CmuDataset::Open(s.out);
  const std::vector<NamedPose> refs = ds.DatabasePoses(3), queries = ds.QueryPoses(3);
  std::vector<fs::path> ref_paths;
  for (const NamedPose& r : refs) ref_paths.push_back(ds.Slice(3).DatabaseDir() / r.name);
  std::map<std::string, double> recall1, recall5;
  for (const std::string method : {"tiny", "densevlad"}) {
    DescriptorOptions o;
    o.method = method;
    o.densevlad.grid_step = 4;  // 256x192 images
    std::vector<std::vector<float>> rd;
    const std::unique_ptr<GlobalDescriptor> d = TrainGlobalDescriptor(o, ref_paths, &rd);
    PlaceIndex index(d->Dimension());
    for (std::size_t i = 0; i < refs.size(); ++i) index.Add(refs[i].name, "", rd[i].data());
    int hits = 0, hits1 = 0, counted = 0;
    for (const NamedPose& q : queries) {
      std::vector<char> positive(refs.size(), 0);
      for (std::size_t i = 0; i < refs.size(); ++i) {
        const double angle = std::acos(std::clamp(
            refs[i].pose.Rotation().row(2).dot(q.pose.Rotation().row(2)), -1.0, 1.0));
        positive[i] = (refs[i].pose.Center() - q.pose.Center()).norm() <= 5 && angle <= M_PI / 6;
      }
      if (std::count(positive.begin(), positive.end(), 1) == 0) continue;
      ++counted;
      const std::vector<float> qd = d->Encode(ds.Slice(3).QueryDir() / q.name);
      const std::vector<RetrievalHit> top = index.Search(qd.data(), 5);
      hits1 += positive[top.front().reference];
      for (const RetrievalHit& h : top) {
        if (positive[h.reference]) {
          ++hits;
          break;
        }
      }
    }
    recall1[method] = static_cast<double>(hits1) / counted;
    recall5[method] = static_cast<double>(hits) / counted;
    std::cout << method << ": Recall@1 " << 100 * recall1[method] << " %, @5 " << 100 * recall5[method] << " % of "
              << counted << " queries, "
              << d->Dimension() << " dimensions\n";
  }
  // The thumbnail is already strong on this short, well-lit slice at @5;
  // the first rank separates the methods.
  EXPECT_GT(recall1["densevlad"], recall1["tiny"]);
  EXPECT_GE(recall5["densevlad"], recall5["tiny"]);
}

}  // namespace
}  // namespace proca
