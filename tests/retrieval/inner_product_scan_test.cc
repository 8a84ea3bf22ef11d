#include "retrieval/inner_product_scan.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include <faiss/utils/fp16.h>
#include <gtest/gtest.h>
#include <omp.h>

namespace proca {
namespace {

std::vector<float> RandomRows(std::mt19937& rng, std::size_t n, int d) {
  std::normal_distribution<float> g(0, 1);
  std::vector<float> v(n * static_cast<std::size_t>(d));
  for (float& x : v) x = g(rng);
  return v;
}

// Double-precision reference ranking.
std::vector<std::size_t> BruteForce(const std::vector<float>& rows, int d, const std::vector<float>& q,
                                    const std::vector<bool>& keep, std::size_t k, std::vector<double>* scores) {
  const std::size_t n = rows.size() / static_cast<std::size_t>(d);
  scores->assign(n, 0);
  std::vector<std::size_t> ids;
  for (std::size_t r = 0; r < n; ++r) {
    if (!keep[r]) continue;
    double s = 0;
    for (int j = 0; j < d; ++j) s += static_cast<double>(rows[r * d + j]) * q[j];
    (*scores)[r] = s;
    ids.push_back(r);
  }
  std::stable_sort(ids.begin(), ids.end(), [&](std::size_t a, std::size_t b) { return (*scores)[a] > (*scores)[b]; });
  if (ids.size() > k) ids.resize(k);
  return ids;
}

// Dimensions that exercise the 32-, 8- and 1-float tails of the kernels,
// and sizes on both sides of the threading threshold.
TEST(InnerProductScanTest, MatchesDoublePrecisionBruteForce) {
  std::mt19937 rng(5);
  for (int d : {3, 8, 31, 64, 100, 256}) {
    for (std::size_t n : {std::size_t{1}, std::size_t{57}, std::size_t{20000}}) {
      const std::vector<float> rows = RandomRows(rng, n, d);
      const std::vector<float> q = RandomRows(rng, 1, d);
      std::vector<double> ref_scores;
      const std::vector<std::size_t> expected = BruteForce(rows, d, q, std::vector<bool>(n, true), 10, &ref_scores);
      const std::vector<ScanHit> hits = InnerProductTopK(rows.data(), n, d, q.data(), 10);
      ASSERT_EQ(hits.size(), expected.size()) << "d " << d << " n " << n;
      for (std::size_t i = 0; i < hits.size(); ++i) {
        EXPECT_EQ(hits[i].row, expected[i]) << "d " << d << " n " << n << " rank " << i;
        EXPECT_NEAR(hits[i].score, ref_scores[expected[i]], 1e-4 * std::sqrt(d)) << "d " << d;
      }
    }
  }
}

TEST(InnerProductScanTest, HalfRowsMatchTheirFloatValues) {
  std::mt19937 rng(8);
  for (int d : {5, 16, 40, 256}) {
    const std::size_t n = 9000;
    std::vector<float> rows = RandomRows(rng, n, d);
    std::vector<std::uint16_t> half(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      half[i] = faiss::encode_fp16(rows[i]);
      rows[i] = faiss::decode_fp16(half[i]);  // the values the half rows hold
    }
    const std::vector<float> q = RandomRows(rng, 1, d);
    const std::vector<ScanHit> a = InnerProductTopK(rows.data(), n, d, q.data(), 10);
    const std::vector<ScanHit> b = InnerProductTopKHalf(half.data(), n, d, q.data(), 10);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].row, b[i].row) << "d " << d;
      EXPECT_NEAR(a[i].score, b[i].score, 1e-4 * std::sqrt(d));
    }
  }
}

TEST(InnerProductScanTest, BitmapRestrictsRowsAndShortBitmapExcludesTheRest) {
  std::mt19937 rng(6);
  const int d = 48;
  const std::size_t n = 5000;
  const std::vector<float> rows = RandomRows(rng, n, d);
  const std::vector<float> q = RandomRows(rng, 1, d);
  // Every third row, and only rows below 4000 (the bitmap ends there).
  std::vector<std::uint8_t> bits(4000 / 8, 0);
  std::vector<bool> keep(n, false);
  for (std::size_t r = 0; r < 4000; r += 3) {
    bits[r / 8] |= static_cast<std::uint8_t>(1u << (r % 8));
    keep[r] = true;
  }
  std::vector<double> ref_scores;
  const std::vector<std::size_t> expected = BruteForce(rows, d, q, keep, 25, &ref_scores);
  const std::vector<ScanHit> hits = InnerProductTopK(rows.data(), n, d, q.data(), 25, bits.data(), bits.size());
  ASSERT_EQ(hits.size(), 25u);
  for (std::size_t i = 0; i < hits.size(); ++i) EXPECT_EQ(hits[i].row, expected[i]);
}

TEST(InnerProductScanTest, FewerRowsThanKAndTiesGoToTheLowerRow) {
  const int d = 4;
  // Rows 0 and 2 tie, row 1 is best, row 3 worst.
  const std::vector<float> rows = {1, 0, 0, 0, 2, 0, 0, 0, 1, 0, 0, 0, -1, 0, 0, 0};
  const std::vector<float> q = {1, 0, 0, 0};
  const std::vector<ScanHit> hits = InnerProductTopK(rows.data(), 4, d, q.data(), 10);
  ASSERT_EQ(hits.size(), 4u);
  EXPECT_EQ(hits[0].row, 1u);
  EXPECT_EQ(hits[1].row, 0u);
  EXPECT_EQ(hits[2].row, 2u);
  EXPECT_EQ(hits[3].row, 3u);
  EXPECT_TRUE(InnerProductTopK(rows.data(), 0, d, q.data(), 3).empty());
}

TEST(InnerProductScanTest, SameHitsOnOneThreadAndOnSeveral) {
  std::mt19937 rng(7);
  const int d = 128;
  const std::size_t n = 30000;  // above the threading threshold
  const std::vector<float> rows = RandomRows(rng, n, d);
  const std::vector<float> q = RandomRows(rng, 1, d);
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  const std::vector<ScanHit> one = InnerProductTopK(rows.data(), n, d, q.data(), 50);
  omp_set_num_threads(3);
  const std::vector<ScanHit> three = InnerProductTopK(rows.data(), n, d, q.data(), 50);
  omp_set_num_threads(before);
  ASSERT_EQ(one.size(), three.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].row, three[i].row);
    EXPECT_EQ(one[i].score, three[i].score);  // each row's dot product is computed the same way
  }
  EXPECT_FALSE(std::string(InnerProductKernelName()).empty());
}

}  // namespace
}  // namespace proca
