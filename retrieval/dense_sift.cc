#include "retrieval/dense_sift.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace proca {
namespace {

constexpr int kOrientations = 8;
constexpr int kCells = 4;
constexpr int kSize = kCells * kCells * kOrientations;  // 128

// Gradient energy below which a descriptor describes flat ground (sky,
// blank wall) and is left out, as DenseVLAD drops low-contrast ones.
constexpr double kMinEnergy = 1e-6;

// SIFT's normalisation, then RootSIFT. False for a descriptor to drop.
bool Normalise(float* d) {
  double n2 = 0;
  for (int k = 0; k < kSize; ++k) n2 += static_cast<double>(d[k]) * d[k];
  if (!(n2 > kMinEnergy)) return false;
  const double inv = 1.0 / std::sqrt(n2);
  n2 = 0;
  for (int k = 0; k < kSize; ++k) {
    d[k] = static_cast<float>(std::min(0.2, d[k] * inv));
    n2 += static_cast<double>(d[k]) * d[k];
  }
  double l1 = 0;
  const double inv2 = 1.0 / std::sqrt(n2);
  for (int k = 0; k < kSize; ++k) {
    d[k] = static_cast<float>(d[k] * inv2);
    l1 += d[k];
  }
  for (int k = 0; k < kSize; ++k) d[k] = static_cast<float>(std::sqrt(d[k] / l1));
  return true;
}

}  // namespace

std::vector<float> DenseRootSiftGrid(const GrayImage& image, int step, const std::vector<float>& bin_sizes) {
  std::vector<float> out;
  if (image.width < 2 || image.height < 2) return out;
  const cv::Mat src(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data()));
  cv::Mat gray;
  src.convertTo(gray, CV_32F, 1.0 / 255);
  // Reserved once: growing a vector of tens of MB is mostly page faults.
  std::size_t total = 0;
  for (float bin : bin_sizes) {
    const float half = 2.0f * bin;
    if (image.width < 2 * half || image.height < 2 * half) continue;
    total += (static_cast<std::size_t>((image.width - 2 * half) / step) + 1) *
             (static_cast<std::size_t>((image.height - 2 * half) / step) + 1);
  }
  out.reserve(total * kSize);
  std::vector<cv::Mat> channel(kOrientations), filtered(kOrientations);
  for (cv::Mat& c : channel) c.create(image.height, image.width, CV_32F);
  for (float bin : bin_sizes) {
    // VLFeat smooths by bin / magnification (3) before taking gradients.
    cv::Mat smooth;
    const double sigma = std::max(0.5, bin / 3.0);
    cv::GaussianBlur(gray, smooth, cv::Size(), sigma, sigma, cv::BORDER_REPLICATE);
    cv::Mat gx, gy;
    cv::Sobel(smooth, gx, CV_32F, 1, 0, 1, 0.5);  // central differences
    cv::Sobel(smooth, gy, CV_32F, 0, 1, 1, 0.5);
    for (cv::Mat& c : channel) c.setTo(0);
    for (int y = 0; y < image.height; ++y) {
      const float* px = gx.ptr<float>(y);
      const float* py = gy.ptr<float>(y);
      for (int x = 0; x < image.width; ++x) {
        const float m = std::sqrt(px[x] * px[x] + py[x] * py[x]);
        if (m <= 0) continue;
        float t = std::atan2(py[x], px[x]) * static_cast<float>(kOrientations / (2 * M_PI));
        if (t < 0) t += kOrientations;
        const int o0 = static_cast<int>(t) % kOrientations;
        const float w1 = t - std::floor(t);
        channel[static_cast<std::size_t>(o0)].ptr<float>(y)[x] += m * (1 - w1);
        channel[static_cast<std::size_t>((o0 + 1) % kOrientations)].ptr<float>(y)[x] += m * w1;
      }
    }
    // The bilinear cell kernel (a triangle 2 bins wide) is two box filters
    // of one bin; its response at a cell centre is that cell's histogram.
    const int b = std::max(1, static_cast<int>(std::lround(bin)));
    for (int o = 0; o < kOrientations; ++o) {
      cv::boxFilter(channel[o], filtered[o], CV_32F, cv::Size(b, b), cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
      cv::boxFilter(filtered[o], channel[o], CV_32F, cv::Size(b, b), cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
    }
    // Cell centres at (i - 1.5) bins from the descriptor centre.
    const float half = 2.0f * bin;
    std::vector<float> d(kSize);
    for (float cy = half; cy + half <= image.height; cy += static_cast<float>(step)) {
      for (float cx = half; cx + half <= image.width; cx += static_cast<float>(step)) {
        for (int j = 0; j < kCells; ++j) {
          const int sy = std::clamp(static_cast<int>(std::lround(cy + (j - 1.5f) * bin)), 0, image.height - 1);
          for (int i = 0; i < kCells; ++i) {
            const int sx = std::clamp(static_cast<int>(std::lround(cx + (i - 1.5f) * bin)), 0, image.width - 1);
            for (int o = 0; o < kOrientations; ++o) {
              // Box filters keep running sums: rounding can dip just below 0.
              d[static_cast<std::size_t>((j * kCells + i) * kOrientations + o)] =
                  std::max(0.f, channel[static_cast<std::size_t>(o)].ptr<float>(sy)[sx]);
            }
          }
        }
        if (Normalise(d.data())) out.insert(out.end(), d.begin(), d.end());
      }
    }
  }
  return out;
}

}  // namespace proca
