#include "localization/descriptor_matching.h"

#include <algorithm>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "localization/sift_features.h"

namespace proca {
namespace {

std::vector<std::uint8_t> RandomDescriptors(std::mt19937& rng, int n) {
  std::vector<std::uint8_t> d(static_cast<std::size_t>(n) * kDescriptorSize);
  std::uniform_int_distribution<int> u(0, 90);
  for (std::uint8_t& b : d) b = static_cast<std::uint8_t>(u(rng));
  return d;
}

TEST(DescriptorMatchingTest, RecoversAPermutationWithSmallNoise) {
  std::mt19937 rng(3);
  const int n = 300;
  const std::vector<std::uint8_t> ref = RandomDescriptors(rng, n);
  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  std::vector<std::uint8_t> query(ref.size());
  std::uniform_int_distribution<int> jitter(-3, 3);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < kDescriptorSize; ++k) {
      const int v = ref[static_cast<std::size_t>(perm[i] * kDescriptorSize + k)] + jitter(rng);
      query[static_cast<std::size_t>(i * kDescriptorSize + k)] = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
    }
  }
  const std::vector<DescriptorMatch> m = MatchDescriptors(query.data(), n, ref.data(), n);
  ASSERT_EQ(m.size(), static_cast<std::size_t>(n));
  for (const DescriptorMatch& x : m) EXPECT_EQ(x.reference, perm[x.query]);
}

TEST(DescriptorMatchingTest, RatioTestRejectsAmbiguousMatchesAndMutualCheckRejectsSharedOnes) {
  std::mt19937 rng(5);
  std::vector<std::uint8_t> ref = RandomDescriptors(rng, 2);
  // Reference 1 is a near copy of reference 0: a query like them is ambiguous.
  std::copy(ref.begin(), ref.begin() + kDescriptorSize, ref.begin() + kDescriptorSize);
  ref[kDescriptorSize] = static_cast<std::uint8_t>(ref[kDescriptorSize] + 1);
  // A query 10 away from reference 0 is about as far from reference 1.
  std::vector<std::uint8_t> query(ref.begin(), ref.begin() + kDescriptorSize);
  query[64] = static_cast<std::uint8_t>(query[64] + 10);
  EXPECT_TRUE(MatchDescriptors(query.data(), 1, ref.data(), 2).empty());
  MatchOptions no_ratio;
  no_ratio.ratio = 1;
  EXPECT_EQ(MatchDescriptors(query.data(), 1, ref.data(), 2, no_ratio).size(), 1u);
  // Two queries, one reference: only the nearer query survives the mutual check.
  std::vector<std::uint8_t> two(query);
  two.insert(two.end(), query.begin(), query.end());
  two[kDescriptorSize + 5] = static_cast<std::uint8_t>(two[kDescriptorSize + 5] + 20);
  const std::vector<DescriptorMatch> m = MatchDescriptors(two.data(), 2, ref.data(), 1);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].query, 0);
  MatchOptions no_mutual;
  no_mutual.mutual = false;
  EXPECT_EQ(MatchDescriptors(two.data(), 2, ref.data(), 1, no_mutual).size(), 2u);
}

TEST(DescriptorMatchingTest, EmptyInputsGiveNoMatches) {
  const std::vector<std::uint8_t> d(kDescriptorSize, 7);
  EXPECT_TRUE(MatchDescriptors(d.data(), 1, nullptr, 0).empty());
  EXPECT_TRUE(MatchDescriptors(nullptr, 0, d.data(), 1).empty());
}

}  // namespace
}  // namespace proca
