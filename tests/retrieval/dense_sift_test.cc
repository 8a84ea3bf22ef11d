#include "retrieval/dense_sift.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <gtest/gtest.h>

namespace proca {
namespace {

GrayImage VerticalEdge(int w, int h) {
  GrayImage g{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w * h))};
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) g.pixels[static_cast<std::size_t>(y * w + x)] = x < w / 2 ? 40 : 200;
  }
  return g;
}

TEST(DenseSiftTest, GridCountAndRootSiftNormalisation) {
  const GrayImage img = VerticalEdge(64, 48);
  // Bin 4: 16 px support, centres from 8 to 56 (x) and 8 to 40 (y) every 4
  // px; only the columns whose bilinear cells (2.5 bins either side of the
  // centre) reach the edge at x = 32 see a gradient: centres 20 to 44, 7
  // columns x 9 rows.
  const std::vector<float> d = DenseRootSiftGrid(img, 4, {4});
  ASSERT_EQ(d.size() % 128, 0u);
  EXPECT_EQ(d.size() / 128, 7u * 9u);
  for (std::size_t i = 0; i < d.size() / 128; ++i) {
    const double n2 = std::inner_product(d.begin() + i * 128, d.begin() + (i + 1) * 128, d.begin() + i * 128, 0.0);
    EXPECT_NEAR(n2, 1.0, 1e-4);  // RootSIFT has unit L2 norm
  }
  // Too small for the support: nothing.
  EXPECT_TRUE(DenseRootSiftGrid(VerticalEdge(10, 10), 4, {4}).empty());
}

TEST(DenseSiftTest, AVerticalEdgePutsItsEnergyInTheHorizontalGradientBins) {
  const GrayImage img = VerticalEdge(64, 48);
  const std::vector<float> d = DenseRootSiftGrid(img, 4, {4});
  // The descriptor centred on the edge, x = 32: the middle of the 7 kept
  // columns of row 0.
  const float* c = d.data() + 3 * 128;
  double along = 0, across = 0;
  for (int cell = 0; cell < 16; ++cell) {
    for (int o = 0; o < 8; ++o) (o == 0 ? along : across) += c[cell * 8 + o] * c[cell * 8 + o];
  }
  // Brightness rises to the right: gradient direction 0 (of 8).
  EXPECT_GT(along, 0.9);
  EXPECT_LT(across, 0.1);
}

// A linear ramp whose gradient points at `degrees` (image axes: x right, y
// down), steep enough that 8-bit rounding is a small part of it.
GrayImage Ramp(int w, int h, double degrees) {
  const double a = degrees * M_PI / 180, c = std::cos(a), s = std::sin(a);
  GrayImage g{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w * h))};
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double v = 128 + 2.5 * ((x - w / 2) * c + (y - h / 2) * s);
      g.pixels[static_cast<std::size_t>(y * w + x)] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
  return g;
}

// Each orientation's share of a descriptor's energy (RootSIFT squared is
// the L1-normalised histogram), summed over its 16 cells.
std::vector<double> OrientationShares(const float* d) {
  std::vector<double> share(8, 0.0);
  for (int cell = 0; cell < 16; ++cell) {
    for (int o = 0; o < 8; ++o) share[static_cast<std::size_t>(o)] += d[cell * 8 + o] * d[cell * 8 + o];
  }
  return share;
}

TEST(DenseSiftTest, AGradientBetweenTwoOrientationsIsSharedByBothInEveryOctant) {
  // Every octant of the circle, at a bin centre and between two bins.
  for (int k = 0; k < 8; ++k) {
    for (const double offset : {0.0, 0.5}) {
      const double degrees = 45.0 * (k + offset);
      const std::vector<float> d = DenseRootSiftGrid(Ramp(40, 40, degrees), 4, {4});
      ASSERT_EQ(d.size(), 128u * 7u * 7u) << degrees;  // centres 8 to 32 px every 4, all on the ramp
      const std::vector<double> share = OrientationShares(d.data() + 24 * 128);  // the middle one
      const std::size_t at = static_cast<std::size_t>(k), next = static_cast<std::size_t>((k + 1) % 8);
      if (offset == 0) {
        EXPECT_GT(share[at], 0.9) << degrees;
      } else {
        EXPECT_NEAR(share[at], 0.5, 0.1) << degrees;
        EXPECT_NEAR(share[next], 0.5, 0.1) << degrees;
      }
    }
  }
}

TEST(DenseSiftTest, TheResultDoesNotDependOnTheThreads) {
  const GrayImage img = Ramp(96, 80, 30);
  const std::vector<float> one = DenseRootSiftGrid(img, 4, {4, 6, 8, 10}, 1);
  EXPECT_FALSE(one.empty());
  EXPECT_EQ(DenseRootSiftGrid(img, 4, {4, 6, 8, 10}, 2), one);
  EXPECT_EQ(DenseRootSiftGrid(img, 4, {4, 6, 8, 10}, 4), one);
}

}  // namespace
}  // namespace proca
