// The report's PNG figures: similarity matrices of codes over a sequence of
// places (the paper's similarity figure), query / retrieved image pairs,
// image strips with column captions, and line charts (cumulative curves). No OpenCV in this header; every PNG is
// written to a temporary name and renamed.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace proca {

// One heat map: entry (i, j) is the cosine similarity of rows[i] and
// columns[j]. With rows[i] and columns[i] taken at the same place, a
// distinctive code shows a bright diagonal.
struct SimilarityPanel {
  std::string title;
  std::vector<std::vector<float>> rows;
  std::vector<std::vector<float>> columns;
};

// Cosine similarities of a panel, rows.size() x columns.size(), row-major.
// Zero vectors have similarity 0 with everything. Throws InputError for
// codes of different sizes.
std::vector<double> CosineSimilarities(const SimilarityPanel& panel);

// Share of rows whose most similar column is the one at its own index:
// the top-1 place recognition rate the diagonal stands for.
double DiagonalTop1(const SimilarityPanel& panel);

// Panels side by side, each scaled to its own min..max (so codes of
// different scales stay readable), titled, with the colour scale noted.
void WriteSimilarityFigure(const std::vector<SimilarityPanel>& panels, const std::filesystem::path& png);

struct ImagePairExample {
  std::filesystem::path query, retrieved;
  std::string caption;  // lines separated by '\n'
  bool correct = false;  // drawn with a green frame, else red
};

// One row per pair: query | retrieved, each scaled to `height` pixels.
void WritePairFigure(const std::vector<ImagePairExample>& pairs, const std::filesystem::path& png, int height = 160);

// Stacks existing PNG strips (e.g. training grids) under a header row with
// one caption per equal-width column.
void WriteCaptionedStrips(const std::vector<std::filesystem::path>& strips, const std::vector<std::string>& columns,
                          const std::filesystem::path& png);

// A line chart of curves over one x axis (linear or log), y from y_min to
// y_max, e.g. the share of queries within x metres.
struct ChartSeries {
  std::string label;
  std::vector<double> x, y;
};
struct LineChart {
  std::string title, x_label, y_label;
  bool log_x = false;
  double x_min = 0, x_max = 1, y_min = 0, y_max = 100;
  std::vector<double> x_ticks;  // labelled grid lines
  std::vector<double> markers;  // dashed vertical lines (the benchmark's thresholds)
  std::vector<ChartSeries> series;
};

// Throws InputError naming `png` for a chart without series, an empty or
// (log) non-positive range, or a series whose x and y differ in length.
void WriteLineChart(const LineChart& chart, const std::filesystem::path& png);

}  // namespace proca
