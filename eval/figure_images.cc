#include "eval/figure_images.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/input_error.h"
#include "dataset/synth/image_files.h"

namespace proca {
namespace {

namespace fs = std::filesystem;

const cv::Scalar kWhite(255, 255, 255), kBlack(0, 0, 0);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

void PutText(cv::Mat& img, const std::string& text, cv::Point at, double scale = 0.45) {
  cv::putText(img, text, at, kFont, scale, kBlack, 1, cv::LINE_AA);
}

void WritePng(const cv::Mat& img, const fs::path& png) {
  if (!png.parent_path().empty()) fs::create_directories(png.parent_path());
  synth::WriteEncodedImage(png, ".png", img.cols, img.rows, img.channels(), img.data, img.step[0]);
}

double Norm(const std::vector<float>& v) {
  double s = 0;
  for (float x : v) s += static_cast<double>(x) * x;
  return std::sqrt(s);
}

cv::Mat Heatmap(const SimilarityPanel& panel, int side) {
  const std::vector<double> sim = CosineSimilarities(panel);
  const int r = static_cast<int>(panel.rows.size()), c = static_cast<int>(panel.columns.size());
  const auto [lo_it, hi_it] = std::minmax_element(sim.begin(), sim.end());
  const double lo = sim.empty() ? 0 : *lo_it, hi = sim.empty() ? 1 : *hi_it;
  cv::Mat gray(r, c, CV_8UC1);
  for (int i = 0; i < r; ++i) {
    for (int j = 0; j < c; ++j) {
      const double v = hi > lo ? (sim[static_cast<std::size_t>(i * c + j)] - lo) / (hi - lo) : 0.5;
      gray.at<std::uint8_t>(i, j) = static_cast<std::uint8_t>(std::lround(255 * v));
    }
  }
  cv::Mat big, colour;
  cv::resize(gray, big, cv::Size(side, side * r / std::max(c, 1)), 0, 0, cv::INTER_NEAREST);
  cv::applyColorMap(big, colour, cv::COLORMAP_VIRIDIS);
  char range[64];
  std::snprintf(range, sizeof range, "cos %.2f..%.2f", lo, hi);
  cv::Mat framed(colour.rows + 44, colour.cols + 8, CV_8UC3, kWhite);
  colour.copyTo(framed(cv::Rect(4, 24, colour.cols, colour.rows)));
  PutText(framed, panel.title, {4, 16});
  PutText(framed, range, {4, framed.rows - 6}, 0.4);
  return framed;
}

cv::Mat ReadScaled(const fs::path& p, int height) {
  cv::Mat img = cv::imread(p.string(), cv::IMREAD_COLOR);
  if (img.empty()) throw InputError::InFile(p.string(), "cannot read the image");
  cv::Mat out;
  cv::resize(img, out, cv::Size(std::max(1, img.cols * height / img.rows), height), 0, 0, cv::INTER_AREA);
  return out;
}

}  // namespace

std::vector<double> CosineSimilarities(const SimilarityPanel& panel) {
  std::vector<double> row_norm, col_norm;
  for (const auto& v : panel.rows) row_norm.push_back(Norm(v));
  for (const auto& v : panel.columns) col_norm.push_back(Norm(v));
  std::vector<double> sim;
  sim.reserve(panel.rows.size() * panel.columns.size());
  for (std::size_t i = 0; i < panel.rows.size(); ++i) {
    for (std::size_t j = 0; j < panel.columns.size(); ++j) {
      const auto& a = panel.rows[i];
      const auto& b = panel.columns[j];
      if (a.size() != b.size()) {
        throw InputError("similarity panel '" + panel.title + "': codes of " + std::to_string(a.size()) + " and " +
                         std::to_string(b.size()) + " values");
      }
      double dot = 0;
      for (std::size_t k = 0; k < a.size(); ++k) dot += static_cast<double>(a[k]) * b[k];
      const double n = row_norm[i] * col_norm[j];
      sim.push_back(n > 0 ? dot / n : 0.0);
    }
  }
  return sim;
}

double DiagonalTop1(const SimilarityPanel& panel) {
  const std::vector<double> sim = CosineSimilarities(panel);
  const std::size_t c = panel.columns.size();
  if (panel.rows.empty() || c == 0) return 0;
  std::size_t hits = 0;
  for (std::size_t i = 0; i < panel.rows.size(); ++i) {
    const auto row = sim.begin() + static_cast<std::ptrdiff_t>(i * c);
    const std::size_t best = static_cast<std::size_t>(std::max_element(row, row + static_cast<std::ptrdiff_t>(c)) - row);
    // A constant row (a code that says nothing) is not a hit.
    const bool flat = *std::min_element(row, row + static_cast<std::ptrdiff_t>(c)) == *(row + static_cast<std::ptrdiff_t>(best));
    if (best == i && !flat) ++hits;
  }
  return static_cast<double>(hits) / static_cast<double>(panel.rows.size());
}

void WriteSimilarityFigure(const std::vector<SimilarityPanel>& panels, const fs::path& png) {
  if (panels.empty()) throw InputError::InFile(png.string(), "no similarity panels to draw");
  std::vector<cv::Mat> tiles;
  int height = 0;
  for (const SimilarityPanel& p : panels) {
    tiles.push_back(Heatmap(p, 240));
    height = std::max(height, tiles.back().rows);
  }
  for (cv::Mat& t : tiles) {
    if (t.rows < height) cv::copyMakeBorder(t, t, 0, height - t.rows, 0, 0, cv::BORDER_CONSTANT, kWhite);
  }
  cv::Mat row;
  cv::hconcat(tiles, row);
  WritePng(row, png);
}

void WritePairFigure(const std::vector<ImagePairExample>& pairs, const fs::path& png, int height) {
  if (pairs.empty()) throw InputError::InFile(png.string(), "no image pairs to draw");
  std::vector<cv::Mat> rows;
  int width = 0;
  for (const ImagePairExample& p : pairs) {
    cv::Mat q = ReadScaled(p.query, height), r = ReadScaled(p.retrieved, height);
    const cv::Scalar frame = p.correct ? cv::Scalar(60, 170, 60) : cv::Scalar(50, 50, 210);
    cv::copyMakeBorder(r, r, 3, 3, 3, 3, cv::BORDER_CONSTANT, frame);
    cv::copyMakeBorder(q, q, 3, 3, 3, 3, cv::BORDER_CONSTANT, kWhite);
    cv::Mat pair;
    cv::hconcat(std::vector<cv::Mat>{q, cv::Mat(q.rows, 6, CV_8UC3, kWhite), r}, pair);
    std::vector<std::string> lines;
    std::istringstream caption(p.caption);
    for (std::string l; std::getline(caption, l);) lines.push_back(l);
    const int top = 6 + 16 * static_cast<int>(lines.size());
    cv::Mat labelled(pair.rows + top, pair.cols, CV_8UC3, kWhite);
    pair.copyTo(labelled(cv::Rect(0, top, pair.cols, pair.rows)));
    for (std::size_t i = 0; i < lines.size(); ++i) PutText(labelled, lines[i], {4, 14 + 16 * static_cast<int>(i)}, i ? 0.36 : 0.42);
    rows.push_back(labelled);
    width = std::max(width, labelled.cols);
  }
  for (cv::Mat& r : rows) {
    if (r.cols < width) cv::copyMakeBorder(r, r, 0, 0, 0, width - r.cols, cv::BORDER_CONSTANT, kWhite);
  }
  cv::Mat all;
  cv::vconcat(rows, all);
  WritePng(all, png);
}

void WriteCaptionedStrips(const std::vector<fs::path>& strips, const std::vector<std::string>& columns,
                          const fs::path& png) {
  if (strips.empty()) throw InputError::InFile(png.string(), "no image strips to stack");
  std::vector<cv::Mat> rows;
  for (const fs::path& s : strips) {
    cv::Mat img = cv::imread(s.string(), cv::IMREAD_COLOR);
    if (img.empty()) throw InputError::InFile(s.string(), "cannot read the image");
    if (!rows.empty() && img.cols != rows.front().cols) {
      throw InputError::InFile(s.string(), "is not as wide as the first strip");
    }
    rows.push_back(img);
  }
  // Header rows: captions alternate between two lines so narrow columns fit.
  const int width = rows.front().cols;
  cv::Mat header(34, width, CV_8UC3, kWhite);
  const int n = static_cast<int>(columns.size());
  for (int i = 0; i < n; ++i) PutText(header, columns[static_cast<std::size_t>(i)], {i * width / n + 2, i % 2 ? 30 : 14}, 0.38);
  rows.insert(rows.begin(), header);
  cv::Mat all;
  cv::vconcat(rows, all);
  WritePng(all, png);
}

namespace {

// Distinct colours (BGR) for up to ten series, then repeated.
const cv::Scalar kSeriesColours[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44},  {40, 39, 214},  {189, 103, 148},
                                     {75, 86, 140},  {194, 119, 227}, {127, 127, 127}, {34, 189, 188}, {207, 190, 23}};

std::string TickLabel(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

void WriteLineChart(const LineChart& chart, const fs::path& png) {
  if (chart.series.empty()) throw InputError::InFile(png.string(), "no curves to draw");
  if (!(chart.x_max > chart.x_min) || !(chart.y_max > chart.y_min) || (chart.log_x && !(chart.x_min > 0))) {
    throw InputError::InFile(png.string(), "the chart's range is empty (or not positive on a log axis)");
  }
  for (const ChartSeries& s : chart.series) {
    if (s.x.size() != s.y.size()) throw InputError::InFile(png.string(), "curve '" + s.label + "': x and y differ in length");
  }
  const int left = 58, right = 240, top = 30, bottom = 48, plot_w = 460, plot_h = 300;
  cv::Mat img(top + plot_h + bottom, left + plot_w + right, CV_8UC3, kWhite);
  const auto fx = [&](double x) {
    const double u = chart.log_x ? std::log10(x / chart.x_min) / std::log10(chart.x_max / chart.x_min)
                                 : (x - chart.x_min) / (chart.x_max - chart.x_min);
    return left + static_cast<int>(std::lround(std::clamp(u, 0.0, 1.0) * plot_w));
  };
  const auto fy = [&](double y) {
    const double v = (y - chart.y_min) / (chart.y_max - chart.y_min);
    return top + plot_h - static_cast<int>(std::lround(std::clamp(v, 0.0, 1.0) * plot_h));
  };
  const cv::Scalar grid(225, 225, 225), axis(90, 90, 90);
  for (double t : chart.x_ticks) {
    if (t < chart.x_min || t > chart.x_max) continue;
    cv::line(img, {fx(t), top}, {fx(t), top + plot_h}, grid, 1);
    const std::string l = TickLabel(t);
    PutText(img, l, {fx(t) - 4 * static_cast<int>(l.size()), top + plot_h + 16}, 0.38);
  }
  for (int i = 0; i <= 5; ++i) {
    const double y = chart.y_min + i * (chart.y_max - chart.y_min) / 5;
    cv::line(img, {left, fy(y)}, {left + plot_w, fy(y)}, grid, 1);
    const std::string l = TickLabel(y);
    PutText(img, l, {left - 8 - 8 * static_cast<int>(l.size()), fy(y) + 4}, 0.38);
  }
  for (double m : chart.markers) {
    if (m < chart.x_min || m > chart.x_max) continue;
    for (int y = top; y < top + plot_h; y += 8) cv::line(img, {fx(m), y}, {fx(m), std::min(y + 4, top + plot_h)}, axis, 1);
  }
  cv::rectangle(img, {left, top}, {left + plot_w, top + plot_h}, axis, 1);
  for (std::size_t k = 0; k < chart.series.size(); ++k) {
    const ChartSeries& s = chart.series[k];
    const cv::Scalar colour = kSeriesColours[k % std::size(kSeriesColours)];
    std::vector<cv::Point> points;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || (chart.log_x && s.x[i] <= 0)) continue;
      points.push_back({fx(s.x[i]), fy(s.y[i])});
    }
    if (points.size() > 1) cv::polylines(img, points, false, colour, 2, cv::LINE_AA);
    const int ly = top + 12 + 18 * static_cast<int>(k);
    cv::line(img, {left + plot_w + 12, ly - 4}, {left + plot_w + 32, ly - 4}, colour, 2, cv::LINE_AA);
    PutText(img, s.label.size() > 30 ? s.label.substr(0, 29) + "." : s.label, {left + plot_w + 36, ly}, 0.38);
  }
  PutText(img, chart.title, {left, 18}, 0.48);
  PutText(img, chart.x_label, {left + plot_w / 2 - 4 * static_cast<int>(chart.x_label.size()), img.rows - 10}, 0.42);
  // The y label runs along the axis: drawn on its own image, rotated.
  cv::Mat label(20, plot_h, CV_8UC3, kWhite), rotated;
  PutText(label, chart.y_label, {std::max(0, plot_h / 2 - 4 * static_cast<int>(chart.y_label.size())), 14}, 0.42);
  cv::rotate(label, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  rotated.copyTo(img(cv::Rect(2, top, rotated.cols, rotated.rows)));
  WritePng(img, png);
}

}  // namespace proca
