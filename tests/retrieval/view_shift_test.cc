#include "retrieval/view_shift.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace proca {
namespace {

// A random C x S x S map, and the same scene moved `dx` columns to the right
// (columns it uncovers are fresh noise).
std::vector<float> RandomMap(std::mt19937& rng, int channels, int size) {
  std::normal_distribution<float> g(0, 1);
  std::vector<float> m(static_cast<std::size_t>(channels) * size * size);
  for (float& v : m) v = g(rng);
  return m;
}

std::vector<float> MovedRight(const std::vector<float>& map, std::mt19937& rng, int channels, int size, int dx) {
  std::normal_distribution<float> g(0, 1);
  std::vector<float> out(map.size());
  for (int c = 0; c < channels; ++c) {
    for (int y = 0; y < size; ++y) {
      for (int x = 0; x < size; ++x) {
        const std::size_t i = (static_cast<std::size_t>(c) * size + y) * size + x;
        out[i] = x - dx >= 0 && x - dx < size ? map[i - dx] : g(rng);
      }
    }
  }
  return out;
}

TEST(ViewShiftTest, BandColumnsAreUnitColumnsOfBandMeans) {
  // 1 channel, 4 x 4, two bands: column x is (mean of rows 0-1, mean of rows 2-3), normalised.
  const std::vector<float> map = {1, 0, 3, 0,  //
                                  1, 0, 1, 0,  //
                                  0, 0, 4, 0,  //
                                  0, 0, 0, 0};
  const std::vector<float> cols = BandColumns(map, 1, 4, 2);
  ASSERT_EQ(cols.size(), 8u);
  EXPECT_FLOAT_EQ(cols[0], 1);  // (1, 0)
  EXPECT_FLOAT_EQ(cols[1], 0);
  EXPECT_FLOAT_EQ(cols[2], 0);  // a zero column stays zero
  EXPECT_FLOAT_EQ(cols[3], 0);
  EXPECT_FLOAT_EQ(cols[4], 2 / std::sqrt(8.f));  // (2, 2)
  EXPECT_FLOAT_EQ(cols[5], 2 / std::sqrt(8.f));
}

TEST(ViewShiftTest, FindsHowFarTheCandidatesSceneMovedAndItsSign) {
  std::mt19937 rng(3);
  const int channels = 6, size = 48;
  const std::vector<float> q = RandomMap(rng, channels, size);
  const std::vector<float> qc = BandColumns(q, channels, size, 4);
  for (int dx : {-7, -2, 0, 3, 11}) {
    const std::vector<float> c = BandColumns(MovedRight(q, rng, channels, size, dx), channels, size, 4);
    const ViewShift v = MatchViewShift(qc, c, size, size / 3);
    EXPECT_NEAR(v.shift * size, dx, 0.5) << dx;
    EXPECT_GT(v.correlation, 0.9) << dx;
  }
  // An unrelated map correlates far less.
  const ViewShift other = MatchViewShift(qc, BandColumns(RandomMap(rng, channels, size), channels, size, 4), size, 16);
  EXPECT_LT(other.correlation, 0.5);
}

// A method whose view shifts are given: candidate "cN" correlates N / 10.
class FixedShifts : public GlobalDescriptor {
 public:
  explicit FixedShifts(bool measures) : measures_(measures) {}
  std::string Method() const override { return "fixed"; }
  int Dimension() const override { return 1; }
  std::vector<float> Encode(const GrayImage&) const override { return {1}; }
  std::vector<float> Encode(const std::filesystem::path&) const override { return {1}; }
  std::vector<float> Encode(const ColorImage&, std::vector<float>*) const override { return {1}; }
  void Save(const std::filesystem::path&) const override {}
  bool MeasuresViewShift() const override { return measures_; }
  std::vector<ViewShift> ViewShifts(const std::filesystem::path&,
                                    const std::vector<ShiftCandidate>& candidates) const override {
    std::vector<ViewShift> out;
    for (const auto& c : candidates) out.push_back({0, std::stoi(c.image.string().substr(1)) / 10.0});
    return out;
  }

 private:
  bool measures_;
};

TEST(ViewShiftTest, TheBestAlignedFrameOfTheTopOnesPlaceComesFirst) {
  // Ranked c2, c5, c9, c7, c8: c9 lies 30 m off (another place), c8 is beyond k.
  const std::vector<ShiftCandidate> candidates = {{"c2"}, {"c5"}, {"c9"}, {"c7"}, {"c8"}};
  const std::vector<Eigen::Vector3d> centres = {{0, 0, 0}, {1, 0, 0}, {30, 0, 0}, {-1.5, 0, 0}, {0.5, 0, 0}};
  ShiftRerankOptions o;
  o.k = 4;
  const std::vector<std::size_t> order = ShiftAlignedOrder(FixedShifts(true), "q", candidates, centres, o);
  EXPECT_EQ(order, (std::vector<std::size_t>{3, 1, 2, 0, 4}));  // c7, c5, (c9 stays), c2, (c8 stays)
  std::vector<std::optional<ViewShift>> measured;
  ShiftAlignedOrder(FixedShifts(true), "q", candidates, centres, o, &measured);
  ASSERT_EQ(measured.size(), candidates.size());  // in the candidates' order, none for c9 and c8
  EXPECT_DOUBLE_EQ(measured[0]->correlation, 0.2);
  EXPECT_DOUBLE_EQ(measured[3]->correlation, 0.7);
  EXPECT_FALSE(measured[2].has_value());
  EXPECT_FALSE(measured[4].has_value());
  o.radius_m = 1.2;  // c7 is now too far from the top-1
  EXPECT_EQ(ShiftAlignedOrder(FixedShifts(true), "q", candidates, centres, o),
            (std::vector<std::size_t>{1, 0, 2, 3, 4}));
  const std::vector<std::size_t> same = {0, 1, 2, 3, 4};
  o.k = 0;
  EXPECT_EQ(ShiftAlignedOrder(FixedShifts(true), "q", candidates, centres, o), same);  // off
  o.k = 4;
  EXPECT_EQ(ShiftAlignedOrder(FixedShifts(false), "q", candidates, centres, o), same);  // no image layout
}

}  // namespace
}  // namespace proca
