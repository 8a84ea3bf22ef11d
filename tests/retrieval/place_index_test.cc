#include "retrieval/place_index.h"

#include <algorithm>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "geometry/input_error.h"

namespace proca {
namespace {

std::vector<float> RandomUnitVector(std::mt19937& rng, int d) {
  std::normal_distribution<float> g(0, 1);
  std::vector<float> v(d);
  for (float& x : v) x = g(rng);
  const float norm = std::sqrt(std::inner_product(v.begin(), v.end(), v.begin(), 0.0f));
  for (float& x : v) x /= norm;
  return v;
}

float Dot(const std::vector<float>& a, const std::vector<float>& b) {
  return std::inner_product(a.begin(), a.end(), b.begin(), 0.0f);
}

TEST(PlaceIndexTest, TopKMatchesBruteForceRanking) {
  std::mt19937 rng(1);
  const int d = 64;
  PlaceIndex index(d);
  std::vector<std::vector<float>> refs;
  for (int i = 0; i < 200; ++i) {
    refs.push_back(RandomUnitVector(rng, d));
    index.Add("ref" + std::to_string(i), i % 2 ? "c1" : "c0", refs.back().data());
  }
  EXPECT_EQ(index.size(), 200u);
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<float> q = RandomUnitVector(rng, d);
    std::vector<std::size_t> order(refs.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return Dot(refs[a], q) > Dot(refs[b], q); });
    const std::vector<RetrievalHit> hits = index.Search(q.data(), 10);
    ASSERT_EQ(hits.size(), 10u);
    for (std::size_t i = 0; i < hits.size(); ++i) {
      EXPECT_EQ(hits[i].reference, order[i]);
      EXPECT_EQ(hits[i].name, "ref" + std::to_string(order[i]));
      EXPECT_NEAR(hits[i].score, Dot(refs[order[i]], q), 1e-5);
    }
  }
}

TEST(PlaceIndexTest, SameCameraRestriction) {
  std::mt19937 rng(2);
  const int d = 16;
  PlaceIndex index(d);
  std::vector<std::vector<float>> refs;
  for (int i = 0; i < 30; ++i) {
    refs.push_back(RandomUnitVector(rng, d));
    index.Add("ref" + std::to_string(i), i < 10 ? "c0" : "c1", refs.back().data());
  }
  // The query is reference 25 itself (camera c1): restricted to c0 it must
  // not come back, and only c0 references may.
  const std::vector<RetrievalHit> c0 = index.Search(refs[25].data(), 50, "c0");
  EXPECT_EQ(c0.size(), 10u);  // the whole c0 group, no more
  for (const RetrievalHit& h : c0) EXPECT_LT(h.reference, 10u);
  const std::vector<RetrievalHit> c1 = index.Search(refs[25].data(), 3, "c1");
  ASSERT_EQ(c1.size(), 3u);
  EXPECT_EQ(c1[0].reference, 25u);
  EXPECT_NEAR(c1[0].score, 1.0f, 1e-5);
  EXPECT_TRUE(index.Search(refs[0].data(), 5, "c9").empty());
}

TEST(PlaceIndexTest, RejectsBadInput) {
  PlaceIndex index(2);
  const float ok[2] = {1, 0};
  const float nan[2] = {NAN, 0};
  index.Add("a", "c0", ok);
  EXPECT_THROW(index.Add("a", "c0", ok), InputError);
  EXPECT_THROW(index.Add("b", "c0", nan), InputError);
  EXPECT_THROW(index.Search(ok, 0), InputError);
  EXPECT_THROW(PlaceIndex(0), InputError);
}

}  // namespace
}  // namespace proca
