#include "eval/figure_images.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "core/input_error.h"
#include "dataset/image_header.h"
#include "dataset/synth/image_files.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

namespace fs = std::filesystem;

SimilarityPanel Panel() {
  // Row i matches column i best; row 1 is the same code as column 1 scaled.
  return {"t", {{1, 0, 0}, {0, 2, 0}, {1, 1, 0}}, {{1, 0.2f, 0}, {0, 1, 0}, {1, 1, 0.1f}}};
}

TEST(FigureImagesTest, CosineSimilaritiesAreScaleFreeAndRowMajor) {
  const std::vector<double> s = CosineSimilarities(Panel());
  ASSERT_EQ(s.size(), 9u);
  EXPECT_NEAR(s[1 * 3 + 1], 1.0, 1e-9);         // (0,2,0) vs (0,1,0)
  EXPECT_NEAR(s[0 * 3 + 1], 0.0, 1e-9);         // orthogonal
  EXPECT_NEAR(s[2 * 3 + 0], (1 + 0.2) / (std::sqrt(2.0) * std::sqrt(1.04)), 1e-6);
  SimilarityPanel zero{"z", {{0, 0, 0}}, {{1, 0, 0}}};
  EXPECT_EQ(CosineSimilarities(zero).front(), 0.0);
}

TEST(FigureImagesTest, DiagonalTop1CountsOwnColumnWinsButNotFlatRows) {
  EXPECT_DOUBLE_EQ(DiagonalTop1(Panel()), 1.0);
  SimilarityPanel shuffled = Panel();
  std::swap(shuffled.columns[0], shuffled.columns[1]);
  EXPECT_NEAR(DiagonalTop1(shuffled), 1.0 / 3, 1e-12);  // only row 2 still wins at its own index
  SimilarityPanel flat{"f", {{1, 0}, {1, 0}}, {{0, 1}, {0, 1}}};  // every similarity 0: says nothing
  EXPECT_DOUBLE_EQ(DiagonalTop1(flat), 0.0);
}

TEST(FigureImagesTest, WritesFiguresAsPngs) {
  testing::TempDir dir;
  WriteSimilarityFigure({Panel(), Panel()}, dir.path() / "sim.png");
  const std::optional<ImageSize> sim = ReadImageSize(dir.path() / "sim.png");
  ASSERT_TRUE(sim.has_value());
  EXPECT_EQ(sim->width, 2 * (240 + 8));  // two panels of 240 px plus margins

  const std::vector<std::uint8_t> rgb(40 * 30 * 3, 90);
  synth::WriteRgbImage(dir.path() / "q.jpg", 40, 30, rgb);
  synth::WriteRgbImage(dir.path() / "r.jpg", 40, 30, rgb);
  WritePairFigure({{dir.path() / "q.jpg", dir.path() / "r.jpg", "Snow: top-1 1.0 m\nname", true}},
                  dir.path() / "pairs.png", 60);
  const std::optional<ImageSize> pairs = ReadImageSize(dir.path() / "pairs.png");
  ASSERT_TRUE(pairs.has_value());
  EXPECT_EQ(pairs->height, 60 + 6 + 6 + 2 * 16);  // image, frames, two caption lines

  synth::WriteRgbImage(dir.path() / "strip.png", 40, 10, rgb);
  WriteCaptionedStrips({dir.path() / "strip.png", dir.path() / "strip.png"}, {"a", "b"}, dir.path() / "s.png");
  EXPECT_EQ(ReadImageSize(dir.path() / "s.png")->height, 34 + 20);

  LineChart chart;
  chart.title = "t";
  chart.log_x = true;
  chart.x_min = 0.01;
  chart.x_max = 100;
  chart.x_ticks = {0.01, 1, 100};
  chart.markers = {0.25};
  chart.series = {{"a", {0.01, 1, 100}, {0, 50, 100}}, {"b", {0.01, 100}, {10, 20}}};
  WriteLineChart(chart, dir.path() / "curve.png");
  const std::optional<ImageSize> curve = ReadImageSize(dir.path() / "curve.png");
  ASSERT_TRUE(curve.has_value());
  EXPECT_EQ(curve->width, 58 + 460 + 240);
  EXPECT_EQ(curve->height, 30 + 300 + 48);
}

TEST(FigureImagesTest, BadInputIsRefusedAndWritesNothing) {
  testing::TempDir dir;
  SimilarityPanel bad{"bad", {{1, 0}}, {{1, 0, 0}}};
  EXPECT_THROW(CosineSimilarities(bad), InputError);
  EXPECT_THROW(WriteSimilarityFigure({bad}, dir.path() / "sim.png"), InputError);
  EXPECT_THROW(WritePairFigure({{dir.path() / "none.jpg", dir.path() / "none.jpg", "x", false}}, dir.path() / "p.png"),
               InputError);
  EXPECT_THROW(WriteSimilarityFigure({}, dir.path() / "e.png"), InputError);
  LineChart chart;
  EXPECT_THROW(WriteLineChart(chart, dir.path() / "c.png"), InputError);  // no series
  chart.series = {{"a", {1, 2}, {1}}};
  EXPECT_THROW(WriteLineChart(chart, dir.path() / "c.png"), InputError);  // x and y differ
  chart.series = {{"a", {1, 2}, {1, 2}}};
  chart.log_x = true;  // x_min 0 on a log axis
  EXPECT_THROW(WriteLineChart(chart, dir.path() / "c.png"), InputError);
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

}  // namespace
}  // namespace proca
