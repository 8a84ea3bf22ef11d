#include "retrieval/dense_sift.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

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

// The plain computation DenseRootSiftGrid shortcuts, one scale at a time:
// 8 full orientation planes (std::atan2), each filtered with two whole-image
// box filters, read at the cell centres, normalised in double.
std::vector<float> PlainDenseRootSift(const GrayImage& image, int step, const std::vector<float>& bins) {
  const cv::Mat src(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data()));
  cv::Mat gray;
  src.convertTo(gray, CV_32F, 1.0 / 255);
  std::vector<float> out;
  for (const float bin : bins) {
    cv::Mat smooth, gx, gy;
    const double sigma = std::max(0.5, bin / 3.0);
    cv::GaussianBlur(gray, smooth, cv::Size(), sigma, sigma, cv::BORDER_REPLICATE);
    cv::Sobel(smooth, gx, CV_32F, 1, 0, 1, 0.5);
    cv::Sobel(smooth, gy, CV_32F, 0, 1, 1, 0.5);
    std::vector<cv::Mat> plane(8);
    for (cv::Mat& p : plane) p = cv::Mat::zeros(image.height, image.width, CV_32F);
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x) {
        const float dx = gx.at<float>(y, x), dy = gy.at<float>(y, x), m = std::sqrt(dx * dx + dy * dy);
        if (m <= 0) continue;
        float t = std::atan2(dy, dx) * static_cast<float>(4 / M_PI);
        if (t < 0) t += 8;
        const int o = static_cast<int>(t) % 8;
        const float w = t - std::floor(t);
        plane[static_cast<std::size_t>(o)].at<float>(y, x) += m * (1 - w);
        plane[static_cast<std::size_t>((o + 1) % 8)].at<float>(y, x) += m * w;
      }
    }
    const int b = std::max(1, static_cast<int>(std::lround(bin)));
    for (cv::Mat& p : plane) {
      cv::Mat once;
      cv::boxFilter(p, once, CV_32F, cv::Size(b, b), cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
      cv::boxFilter(once, p, CV_32F, cv::Size(b, b), cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
    }
    const float half = 2 * bin;
    for (float cy = half; cy + half <= image.height; cy += static_cast<float>(step)) {
      for (float cx = half; cx + half <= image.width; cx += static_cast<float>(step)) {
        std::vector<double> d;
        for (int j = 0; j < 4; ++j) {
          const int sy = std::clamp(static_cast<int>(std::lround(cy + (j - 1.5f) * bin)), 0, image.height - 1);
          for (int i = 0; i < 4; ++i) {
            const int sx = std::clamp(static_cast<int>(std::lround(cx + (i - 1.5f) * bin)), 0, image.width - 1);
            for (const cv::Mat& p : plane) d.push_back(std::max(0.f, p.at<float>(sy, sx)));
          }
        }
        const double n = std::sqrt(std::inner_product(d.begin(), d.end(), d.begin(), 0.0));
        if (!(n * n > 1e-6)) continue;
        double l1 = 0;
        for (double& v : d) l1 += (v = std::min(0.2, v / n));
        for (const double v : d) out.push_back(static_cast<float>(std::sqrt(v / l1)));
      }
    }
  }
  return out;
}

TEST(DenseSiftTest, MatchesThePlainComputationForEveryCellSize) {
  // Odd and fractional cell sizes put cell centres on the last pixel, where
  // the second box filter reads the zeros outside the first one's output.
  std::mt19937 rng(11);
  for (const int step : {2, 3}) {
    GrayImage g{67, 45, std::vector<std::uint8_t>(67 * 45)};
    for (std::uint8_t& p : g.pixels) p = static_cast<std::uint8_t>(rng() % 256);
    const std::vector<float> bins = {3, 4, 4.5f, 7};
    const std::vector<float> plain = PlainDenseRootSift(g, step, bins), fast = DenseRootSiftGrid(g, step, bins, 2);
    ASSERT_EQ(fast.size(), plain.size()) << step;
    ASSERT_FALSE(plain.empty());
    double worst = 0;
    for (std::size_t i = 0; i < plain.size(); ++i) {
      worst = std::max(worst, static_cast<double>(std::abs(fast[i] - plain[i])));
    }
    // Single-precision sums and the polynomial atan; the square root
    // magnifies differences of values near zero.
    EXPECT_LT(worst, 2e-4) << step;
  }
}

// vl_phow's smoothing: sigma = sqrt((bin / M)^2 - 1/4), none once that is
// below a tenth of a pixel; 0 keeps sigma = bin / 3, at least 0.5.
TEST(DenseSiftTest, SmoothingFollowsTheChosenRule) {
  EXPECT_DOUBLE_EQ(DenseSiftSmoothing(6, 6), std::sqrt(0.75));
  EXPECT_NEAR(DenseSiftSmoothing(10, 6), 1.5899, 1e-4);
  EXPECT_EQ(DenseSiftSmoothing(3, 6), 0);
  EXPECT_DOUBLE_EQ(DenseSiftSmoothing(9, 0), 3);
  EXPECT_DOUBLE_EQ(DenseSiftSmoothing(1, 0), 0.5);
  const GrayImage img = VerticalEdge(64, 48);  // a step: its gradient spreads with the smoothing
  EXPECT_NE(DenseRootSiftGrid(img, 4, {4}, 1, 6), DenseRootSiftGrid(img, 4, {4}, 1, 0));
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
