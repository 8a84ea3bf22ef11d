#include "localization/sift_features.h"

#include <cmath>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

TEST(SiftFeaturesTest, RootSiftBytesFollowColmap) {
  std::vector<float> sift(kDescriptorSize, 0.f);
  sift[0] = 3;  // L1 = 4: sqrt(3/4) * 512 = 443.4, sqrt(1/4) * 512 = 256 -> clamped
  sift[1] = 1;
  std::vector<std::uint8_t> out(kDescriptorSize);
  SiftToRootSiftBytes(sift.data(), out.data());
  EXPECT_EQ(out[0], 255);
  EXPECT_EQ(out[1], 255);
  EXPECT_EQ(out[2], 0);
  std::fill(sift.begin(), sift.end(), 1.f);  // sqrt(1/128) * 512 = 45.25
  SiftToRootSiftBytes(sift.data(), out.data());
  EXPECT_EQ(out[77], 45);
}

TEST(SiftFeaturesTest, BlobKeypointIsInColmapPixelConvention) {
  // A dark Gaussian blob centred on the pixel whose centre OpenCV calls
  // (60, 45) and COLMAP calls (60.5, 45.5).
  const int w = 128, h = 96;
  std::vector<std::uint8_t> img(w * h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double r2 = (x - 60.0) * (x - 60.0) + (y - 45.0) * (y - 45.0);
      img[static_cast<std::size_t>(y * w + x)] = static_cast<std::uint8_t>(200 - 150 * std::exp(-r2 / (2 * 16.0)));
    }
  }
  const ImageFeatures f = ExtractSiftFeatures(img.data(), w, h);
  ASSERT_GE(f.size(), 1u);
  double best = 1e9;
  for (const Eigen::Vector2f& k : f.keypoints) {
    best = std::min(best, (k - Eigen::Vector2f(60.5f, 45.5f)).cast<double>().norm());
  }
  EXPECT_LT(best, 0.05);
  EXPECT_EQ(f.descriptors.size(), f.size() * kDescriptorSize);
}

TEST(SiftFeaturesTest, KeepsAtMostTheRequestedNumberOnTexture) {
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> u(0, 255);
  const int w = 256, h = 192;
  std::vector<std::uint8_t> img(w * h);
  for (std::uint8_t& p : img) p = static_cast<std::uint8_t>(u(rng));
  SiftOptions o;
  o.max_features = 100;
  const ImageFeatures f = ExtractSiftFeatures(img.data(), w, h, o);
  EXPECT_GT(f.size(), 50u);
  EXPECT_LE(f.size(), 100u);
  for (std::size_t i = 0; i < f.size(); ++i) {
    EXPECT_GE(f.keypoints[i].x(), 0.f);
    EXPECT_LE(f.keypoints[i].x(), static_cast<float>(w));
    double n2 = 0;
    for (int k = 0; k < kDescriptorSize; ++k) n2 += std::pow(f.descriptors[i * kDescriptorSize + k], 2);
    EXPECT_NEAR(std::sqrt(n2), 512, 25);  // RootSIFT has unit L2 norm before the 512 scale
  }
}

TEST(SiftFeaturesTest, UnreadableImageIsNamed) {
  testing::TempDir dir;
  const auto bad = dir.Write("bad.jpg", "not a jpeg");
  EXPECT_THAT([&] { ExtractSiftFeatures(bad); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("bad.jpg: cannot read the image")));
}

}  // namespace
}  // namespace proca
