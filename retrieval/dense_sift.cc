#include "retrieval/dense_sift.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/parallel_for.h"

namespace proca {
namespace {

constexpr int kOrientations = 8;
constexpr int kCells = 4;
constexpr int kSize = kCells * kCells * kOrientations;  // 128

// Gradient energy below which a descriptor describes flat ground (sky,
// blank wall) and is left out, as DenseVLAD drops low-contrast ones.
constexpr double kMinEnergy = 1e-6;

// Sum of d[k] (squared when `square`) over a descriptor, in eight lanes so
// that the compiler can vectorise it (a single running sum cannot be
// reordered).
template <bool square>
float LaneSum(const float* d) {
  float lane[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (int k = 0; k < kSize; k += 8) {
    for (int l = 0; l < 8; ++l) lane[l] += square ? d[k + l] * d[k + l] : d[k + l];
  }
  return ((lane[0] + lane[4]) + (lane[1] + lane[5])) + ((lane[2] + lane[6]) + (lane[3] + lane[7]));
}

// SIFT's normalisation (L2, clamp at 0.2, L2), then RootSIFT (L1, square
// root). RootSIFT does not depend on the scale of its input, so the second
// L2 step is folded into the L1 one. False for a descriptor to drop.
bool Normalise(float* d) {
  const float n2 = LaneSum<true>(d);
  if (!(n2 > kMinEnergy)) return false;
  const float inv = 1.0f / std::sqrt(n2);
  for (int k = 0; k < kSize; ++k) d[k] = std::min(0.2f, d[k] * inv);
  const float inv_l1 = 1.0f / LaneSum<false>(d);
  for (int k = 0; k < kSize; ++k) d[k] = std::sqrt(d[k] * inv_l1);
  return true;
}

// atan2(y, x) in eighths of a turn, in [0, 8]: an odd polynomial for atan
// on [0, 1] (least-squares minimax fit, error below 4e-7 rad, float's own
// resolution near pi) and the octant symmetries. Branch-free, so a row of
// pixels vectorises, where std::atan2 was the costliest call here.
float OrientationEighths(float y, float x) {
  const float ax = std::abs(x), ay = std::abs(y);
  const float lo = std::min(ax, ay), hi = std::max(ax, ay);
  const float z = hi > 0 ? lo / hi : 0.f, z2 = z * z;
  float a = 6.811792828e-03f;
  a = a * z2 - 3.360421945e-02f;
  a = a * z2 + 7.962367159e-02f;
  a = a * z2 - 1.323334210e-01f;
  a = a * z2 + 1.980781559e-01f;
  a = a * z2 - 3.331736806e-01f;
  a = a * z2 + 9.999961116e-01f;
  a *= z;  // atan(lo / hi), in [0, pi / 4]
  constexpr float kEighths = 4.0f / static_cast<float>(M_PI);  // 8 / (2 pi)
  float t = a * kEighths;            // [0, 1]
  t = ay > ax ? 2.f - t : t;         // first quadrant: [0, 2]
  t = x < 0 ? 4.f - t : t;           // upper half: [0, 4]
  return y < 0 ? 8.f - t : t;        // [0, 8]; 8 is orientation 0
}

// The pixel (clamped) of each cell's centre, for every descriptor centre
// along one axis: entry [p * kCells + i] is cell i of centre p.
std::vector<int> CellCentres(int length, int step, float bin) {
  std::vector<int> at;
  const float half = 2.0f * bin;
  for (float c = half; c + half <= length; c += static_cast<float>(step)) {
    for (int i = 0; i < kCells; ++i) {
      at.push_back(std::clamp(static_cast<int>(std::lround(c + (i - 1.5f) * bin)), 0, length - 1));
    }
  }
  return at;
}

// The weights of the bilinear cell kernel at `centre` along one axis of
// `length` px: a triangle, as two box filters of `b` px (anchored at b / 2,
// as OpenCV's) applied one after the other, each reading zeros outside the
// image — so near a border the second box also loses the first one's sums
// centred outside it. weight[u] is for pixel centre - 2 (b / 2) + u.
std::vector<float> CellWeights(int centre, int b, int length) {
  const int a = b / 2, first = centre - 2 * a;
  std::vector<float> weight(static_cast<std::size_t>(2 * b - 1), 0.f);
  for (int s = std::max(0, centre - a); s <= std::min(length - 1, centre + b - 1 - a); ++s) {
    for (int t = std::max(0, s - a); t <= std::min(length - 1, s + b - 1 - a); ++t) {
      weight[static_cast<std::size_t>(t - first)] += 1.f;
    }
  }
  return weight;
}

// Sorted distinct values of `at`, and for each pixel its place among them
// (-1 where it is not one).
std::vector<int> Distinct(const std::vector<int>& at, int length, std::vector<int>* place) {
  std::vector<int> d = at;
  std::sort(d.begin(), d.end());
  d.erase(std::unique(d.begin(), d.end()), d.end());
  place->assign(static_cast<std::size_t>(length), -1);
  for (std::size_t i = 0; i < d.size(); ++i) (*place)[static_cast<std::size_t>(d[i])] = static_cast<int>(i);
  return d;
}

// One scale's descriptors, their cells at columns `xs` and rows `ys`
// (CellCentres), written from `out` on; returns how many were kept.
std::size_t ScaleDescriptors(const cv::Mat& gray, float bin, double smoothing_magnif, const std::vector<int>& xs,
                             const std::vector<int>& ys, float* out) {
  const int width = gray.cols, height = gray.rows;
  if (xs.empty() || ys.empty()) return 0;  // no descriptor of this scale fits
  // A new buffer when smoothed: `gray` is shared by the scales running in parallel.
  cv::Mat smooth;
  const double sigma = DenseSiftSmoothing(bin, smoothing_magnif);
  if (sigma > 0) {
    cv::GaussianBlur(gray, smooth, cv::Size(), sigma, sigma, cv::BORDER_REPLICATE);
  } else {
    smooth = gray;
  }
  cv::Mat gx, gy;
  cv::Sobel(smooth, gx, CV_32F, 1, 0, 1, 0.5);  // central differences
  cv::Sobel(smooth, gy, CV_32F, 0, 1, 1, 0.5);
  // The gradient split into 8 orientation channels with linear
  // interpolation, interleaved: pixel (x, y) is binned[(y * width + x) * 8 + o].
  const std::size_t row_size = static_cast<std::size_t>(width) * kOrientations;
  std::vector<float> binned(static_cast<std::size_t>(height) * row_size);
  for (int y = 0; y < height; ++y) {
    const float* px = gx.ptr<float>(y);
    const float* py = gy.ptr<float>(y);
    float* row = binned.data() + static_cast<std::size_t>(y) * row_size;
    for (int x = 0; x < width; ++x) {
      const float m = std::sqrt(px[x] * px[x] + py[x] * py[x]);
      const float t = OrientationEighths(py[x], px[x]);
      for (int o = 0; o < kOrientations; ++o) {
        float d = std::abs(t - static_cast<float>(o));
        d = std::min(d, kOrientations - d);  // around the circle
        row[x * kOrientations + o] = m * std::max(0.f, 1.f - d);
      }
    }
  }
  // The cell kernel, evaluated only where cells are read: along x on every
  // row at the cell columns, then along y at the cell rows.
  const int b = std::max(1, static_cast<int>(std::lround(bin)));
  const int taps = 2 * b - 1, reach = 2 * (b / 2);  // kernel size, and its extent before the centre
  std::vector<int> column_of, row_of;
  const std::vector<int> columns = Distinct(xs, width, &column_of), rows = Distinct(ys, height, &row_of);
  const std::size_t nc = columns.size(), line = nc * kOrientations;
  std::vector<std::vector<float>> column_weights(nc);
  for (std::size_t c = 0; c < nc; ++c) column_weights[c] = CellWeights(columns[c], b, width);
  std::vector<float> across(static_cast<std::size_t>(height) * line);
  for (int y = 0; y < height; ++y) {
    const float* in = binned.data() + static_cast<std::size_t>(y) * row_size;
    float* o = across.data() + static_cast<std::size_t>(y) * line;
    for (std::size_t c = 0; c < nc; ++c) {
      float sum[kOrientations] = {0, 0, 0, 0, 0, 0, 0, 0};  // in registers, not in `across`
      for (int u = 0; u < taps; ++u) {
        const float w = column_weights[c][static_cast<std::size_t>(u)];
        if (w == 0) continue;  // also every tap outside the image
        const float* at = in + (columns[c] - reach + u) * kOrientations;
        for (int k = 0; k < kOrientations; ++k) sum[k] += w * at[k];
      }
      std::copy(sum, sum + kOrientations, o + c * kOrientations);
    }
  }
  std::vector<float> cells(rows.size() * line, 0.f);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    float* o = cells.data() + r * line;
    const std::vector<float> row_weights = CellWeights(rows[r], b, height);
    for (int u = 0; u < taps; ++u) {
      const float w = row_weights[static_cast<std::size_t>(u)];
      if (w == 0) continue;
      const float* in = across.data() + static_cast<std::size_t>(rows[r] - reach + u) * line;
      for (std::size_t k = 0; k < line; ++k) o[k] += w * in[k];
    }
  }
  // Where each descriptor's cells start in `cells`, along x and along y.
  std::vector<std::size_t> x_at(xs.size()), y_at(ys.size());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    x_at[i] = static_cast<std::size_t>(column_of[static_cast<std::size_t>(xs[i])]) * kOrientations;
  }
  for (std::size_t j = 0; j < ys.size(); ++j) {
    y_at[j] = static_cast<std::size_t>(row_of[static_cast<std::size_t>(ys[j])]) * line;
  }
  const std::size_t nx = xs.size() / kCells, ny = ys.size() / kCells;
  std::size_t kept = 0;
  for (std::size_t py = 0; py < ny; ++py) {
    for (std::size_t px = 0; px < nx; ++px) {
      float* d = out + kept * kSize;
      for (std::size_t j = 0; j < kCells; ++j) {
        for (std::size_t i = 0; i < kCells; ++i) {
          const float* cell = cells.data() + y_at[py * kCells + j] + x_at[px * kCells + i];
          std::copy(cell, cell + kOrientations, d + (j * kCells + i) * kOrientations);
        }
      }
      if (Normalise(d)) ++kept;
    }
  }
  return kept;
}

}  // namespace

double DenseSiftSmoothing(float bin, double smoothing_magnif) {
  if (smoothing_magnif <= 0) return std::max(0.5, bin / 3.0);
  // vl_phow: the image is taken to be blurred by 1/2 px already. Below a
  // tenth of a pixel a Gaussian changes nothing worth a pass.
  const double s = bin / smoothing_magnif;
  const double sigma = std::sqrt(std::max(0.0, s * s - 0.25));
  return sigma < 0.1 ? 0 : sigma;
}

std::vector<float> DenseRootSiftGrid(const GrayImage& image, int step, const std::vector<float>& bin_sizes,
                                     int threads, double smoothing_magnif) {
  std::vector<float> out;
  if (image.width < 2 || image.height < 2) return out;
  const cv::Mat src(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data()));
  cv::Mat gray;
  src.convertTo(gray, CV_32F, 1.0 / 255);
  // Each scale gets room for all its descriptors; the scales run in
  // parallel, and the gaps left by dropped ones are closed afterwards.
  const std::size_t scales = bin_sizes.size();
  std::vector<std::vector<int>> xs(scales), ys(scales);
  std::vector<std::size_t> start(scales + 1, 0), kept(scales, 0);
  for (std::size_t s = 0; s < scales; ++s) {
    xs[s] = CellCentres(image.width, step, bin_sizes[s]);
    ys[s] = CellCentres(image.height, step, bin_sizes[s]);
    start[s + 1] = start[s] + (xs[s].size() / kCells) * (ys[s].size() / kCells);
  }
  out.resize(start.back() * kSize);
  ParallelFor(scales, threads, [&](std::size_t s) {
    kept[s] = ScaleDescriptors(gray, bin_sizes[s], smoothing_magnif, xs[s], ys[s], out.data() + start[s] * kSize);
  });
  std::size_t end = 0;
  for (std::size_t s = 0; s < scales; ++s) {
    if (end != start[s]) {
      std::memmove(out.data() + end * kSize, out.data() + start[s] * kSize, kept[s] * kSize * sizeof(float));
    }
    end += kept[s];
  }
  out.resize(end * kSize);
  return out;
}

}  // namespace proca
