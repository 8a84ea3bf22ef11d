#include "retrieval/place_index.h"

#include <algorithm>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "core/input_error.h"
#include "support/temp_dir.h"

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

// Clustered unit vectors, as place descriptors are (many views of a few
// places), rather than uniform ones that no approximate index can order.
std::vector<std::vector<float>> ClusteredUnitVectors(std::mt19937& rng, int n, int d, int clusters) {
  std::vector<std::vector<float>> centres;
  for (int c = 0; c < clusters; ++c) centres.push_back(RandomUnitVector(rng, d));
  std::normal_distribution<float> g(0, 0.08f);
  std::vector<std::vector<float>> out;
  for (int i = 0; i < n; ++i) {
    std::vector<float> v = centres[static_cast<std::size_t>(i % clusters)];
    for (float& x : v) x += g(rng);
    const float norm = std::sqrt(Dot(v, v));
    for (float& x : v) x /= norm;
    out.push_back(v);
  }
  return out;
}

class PlaceIndexTypeTest : public ::testing::TestWithParam<std::string> {};

TEST_P(PlaceIndexTypeTest, AgreesWithExactSearchSavesLoadsAndKeepsTheCamera) {
  std::mt19937 rng(3);
  const int d = 64, n = 2000;
  const std::vector<std::vector<float>> refs = ClusteredUnitVectors(rng, n, d, 100);
  PlaceIndexOptions o;
  o.type = IndexTypeNamed(GetParam());
  PlaceIndex exact(d), index(d, o);
  for (int i = 0; i < n; ++i) {
    exact.Add("r" + std::to_string(i), i % 2 ? "c1" : "c0", refs[static_cast<std::size_t>(i)].data());
    index.Add("r" + std::to_string(i), i % 2 ? "c1" : "c0", refs[static_cast<std::size_t>(i)].data());
  }
  exact.Finish();
  index.Finish();
  // Recall@10 of the approximate index against the exact top-10, and every
  // reference finding itself.
  const std::vector<std::vector<float>> queries = ClusteredUnitVectors(rng, 100, d, 100);
  double overlap = 0;
  int self = 0;
  for (std::size_t qi = 0; qi < queries.size(); ++qi) {
    std::vector<std::string> truth;
    for (const RetrievalHit& h : exact.Search(queries[qi].data(), 10)) truth.push_back(h.name);
    for (const RetrievalHit& h : index.Search(queries[qi].data(), 10)) {
      overlap += std::count(truth.begin(), truth.end(), h.name);
    }
    const std::size_t r = qi * 20;
    self += index.Search(refs[r].data(), 1).front().reference == r;
  }
  overlap /= 10.0 * static_cast<double>(queries.size());
  const double floor = o.type == IndexType::kIvfPq ? 0.5 : 0.95;
  EXPECT_GE(overlap, floor) << NameOf(o.type);
  EXPECT_GE(self, o.type == IndexType::kIvfPq ? 90 : 100) << NameOf(o.type);
  EXPECT_GT(index.BytesPerReference(), 0.0);
  if (o.type == IndexType::kFlat16) {
    EXPECT_LT(index.BytesPerReference(), 0.6 * exact.BytesPerReference());
  }
  if (o.type == IndexType::kIvfPq) {
    // 32-byte codes and ids, plus codebooks that 2,000 entries do not amortise.
    EXPECT_LT(index.BytesPerReference(), 0.4 * exact.BytesPerReference());
  }

  // Save and load: the same hits, scores included.
  testing::TempDir dir;
  index.Save(dir / "index.faiss");
  EXPECT_FALSE(std::filesystem::exists(dir / "index.faiss.partial"));
  std::vector<std::string> names, cameras;
  for (int i = 0; i < n; ++i) {
    names.push_back("r" + std::to_string(i));
    cameras.push_back(i % 2 ? "c1" : "c0");
  }
  const PlaceIndex loaded = PlaceIndex::Load(dir / "index.faiss", o, names, cameras);
  for (const std::vector<float>& q : queries) {
    const std::vector<RetrievalHit> a = index.Search(q.data(), 10), b = loaded.Search(q.data(), 10);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].name, b[i].name);
      EXPECT_EQ(a[i].score, b[i].score);
    }
    // Same camera: only that camera's references, as many as asked.
    const std::vector<RetrievalHit> c1 = loaded.Search(q.data(), 10, "c1");
    EXPECT_EQ(c1.size(), 10u);
    for (const RetrievalHit& h : c1) EXPECT_EQ(h.reference % 2, 1u);
  }
  EXPECT_THROW(PlaceIndex::Load(dir / "index.faiss", o, {"a"}, {"c0"}), InputError);
  // A file of another type under this manifest's type is refused (the
  // exact types' searches read the storage directly).
  PlaceIndexOptions other = o;
  other.type = o.type == IndexType::kFlat ? IndexType::kFlat16 : IndexType::kFlat;
  EXPECT_THROW(PlaceIndex::Load(dir / "index.faiss", other, names, cameras), InputError);
  dir.Write("junk.faiss", "not an index");
  EXPECT_THROW(PlaceIndex::Load(dir / "junk.faiss", o, names, cameras), InputError);
}

INSTANTIATE_TEST_SUITE_P(Types, PlaceIndexTypeTest, ::testing::Values("flat", "flat16", "hnsw", "ivfpq"));

TEST(PlaceIndexTest, IvfpqRefusesTooFewReferencesAndUnknownTypesAreRefused) {
  std::mt19937 rng(4);
  PlaceIndexOptions o;
  o.type = IndexType::kIvfPq;
  PlaceIndex index(32, o);
  for (int i = 0; i < 100; ++i) index.Add("r" + std::to_string(i), "c0", RandomUnitVector(rng, 32).data());
  EXPECT_THROW(index.Finish(), InputError);
  EXPECT_THROW(IndexTypeNamed("lsh"), InputError);
  for (const std::string& n : IndexTypeNames()) EXPECT_EQ(NameOf(IndexTypeNamed(n)), n);
}

}  // namespace
}  // namespace proca
