// Top-k search cost against the database size, descriptor size and index
// type. The exact scans run on random unit vectors (their cost does not
// depend on the content); the comparison of types runs on clustered data,
// on which recall of the approximate types means something.
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <faiss/IndexFlat.h>
#include <omp.h>

#include "retrieval/inner_product_scan.h"
#include "retrieval/place_index.h"

namespace proca {
namespace {

std::vector<float> RandomUnit(std::mt19937& rng, int d) {
  std::normal_distribution<float> g(0, 1);
  std::vector<float> v(static_cast<std::size_t>(d));
  double n = 0;
  for (float& x : v) {
    x = g(rng);
    n += static_cast<double>(x) * x;
  }
  for (float& x : v) x = static_cast<float>(x / std::sqrt(n));
  return v;
}

void BM_ExactSearchTop10(benchmark::State& state) {
  const int entries = static_cast<int>(state.range(0)), d = static_cast<int>(state.range(1));
  std::mt19937 rng(1);
  PlaceIndex index(d);
  for (int i = 0; i < entries; ++i) index.Add("r" + std::to_string(i), i % 2 ? "c1" : "c0", RandomUnit(rng, d).data());
  const std::vector<float> q = RandomUnit(rng, d);
  for (auto _ : state) benchmark::DoNotOptimize(index.Search(q.data(), 10));
  state.SetLabel(std::to_string(entries) + " entries x " + std::to_string(d) + " floats, " +
                 InnerProductKernelName() + ", " + std::to_string(omp_get_max_threads()) + " threads");
}
BENCHMARK(BM_ExactSearchTop10)
    ->ArgsProduct({{1000, 10000, 100000}, {256, 2048}})
    ->Unit(benchmark::kMillisecond);

// The baseline the flat index's scan replaced: FAISS's own single-query
// search over the same data (Debian's build: baseline SSE2, one thread).
void BM_FaissFlatSearchTop10(benchmark::State& state) {
  const int entries = static_cast<int>(state.range(0)), d = static_cast<int>(state.range(1));
  std::mt19937 rng(1);
  faiss::IndexFlatIP index(d);
  for (int i = 0; i < entries; ++i) index.add(1, RandomUnit(rng, d).data());
  const std::vector<float> q = RandomUnit(rng, d);
  std::vector<float> scores(10);
  std::vector<faiss::Index::idx_t> labels(10);
  for (auto _ : state) index.search(1, q.data(), 10, scores.data(), labels.data());
}
BENCHMARK(BM_FaissFlatSearchTop10)->ArgsProduct({{100000}, {256}})->Unit(benchmark::kMillisecond);

void BM_ExactSearchTop10SameCamera(benchmark::State& state) {
  const int entries = static_cast<int>(state.range(0)), d = 256;
  std::mt19937 rng(2);
  PlaceIndex index(d);
  for (int i = 0; i < entries; ++i) index.Add("r" + std::to_string(i), i % 2 ? "c1" : "c0", RandomUnit(rng, d).data());
  const std::vector<float> q = RandomUnit(rng, d);
  for (auto _ : state) benchmark::DoNotOptimize(index.Search(q.data(), 10, "c1"));
}
BENCHMARK(BM_ExactSearchTop10SameCamera)->Arg(100000)->Unit(benchmark::kMillisecond);

// Every index type over one clustered database (1,000 centres, each entry
// a centre plus noise: what map descriptors look like, unlike uniform
// random vectors, which no approximate index can rank). Each (size, type)
// is built once per run; the build time, the bytes per entry and recall@10
// against the exact scan over 200 held-out queries are reported as
// counters, the timed loop is the search alone.
struct BuiltIndex {
  PlaceIndex index;
  double build_s = 0;
  double recall10 = 0;
  std::vector<std::vector<float>> queries;
};

std::vector<float> NearCentre(std::mt19937& rng, const std::vector<std::vector<float>>& centres, int d) {
  std::uniform_int_distribution<std::size_t> pick(0, centres.size() - 1);
  std::normal_distribution<float> g(0, 0.5f / std::sqrt(static_cast<float>(d)));
  std::vector<float> v = centres[pick(rng)];
  double n = 0;
  for (float& x : v) {
    x += g(rng);
    n += static_cast<double>(x) * x;
  }
  for (float& x : v) x = static_cast<float>(x / std::sqrt(n));
  return v;
}

const BuiltIndex& Built(int entries, const std::string& type) {
  static std::map<std::pair<int, std::string>, std::unique_ptr<BuiltIndex>> cache;
  auto& slot = cache[{entries, type}];
  if (slot) return *slot;
  const int d = 256;
  std::mt19937 rng(3);
  std::vector<std::vector<float>> centres;
  for (int i = 0; i < 1000; ++i) centres.push_back(RandomUnit(rng, d));
  PlaceIndexOptions o;
  o.type = IndexTypeNamed(type);
  PlaceIndex exact(d), index(d, o);
  std::vector<std::vector<float>> data;
  for (int i = 0; i < entries; ++i) data.push_back(NearCentre(rng, centres, d));
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < entries; ++i) index.Add("r" + std::to_string(i), i % 2 ? "c1" : "c0", data[i].data());
  index.Finish();
  const double build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (int i = 0; i < entries; ++i) exact.Add("r" + std::to_string(i), "", data[i].data());
  slot = std::make_unique<BuiltIndex>(BuiltIndex{std::move(index), build_s, 0, {}});
  double found = 0;
  for (int q = 0; q < 200; ++q) {
    slot->queries.push_back(NearCentre(rng, centres, d));
    std::set<std::size_t> truth;
    for (const RetrievalHit& h : exact.Search(slot->queries.back().data(), 10)) truth.insert(h.reference);
    for (const RetrievalHit& h : slot->index.Search(slot->queries.back().data(), 10)) found += truth.count(h.reference);
  }
  slot->recall10 = found / (200.0 * 10);
  return *slot;
}

void BM_SearchTop10ByType(benchmark::State& state) {
  static const char* kTypes[] = {"flat", "flat16", "hnsw", "ivfpq"};
  const int entries = static_cast<int>(state.range(0));
  const std::string type = kTypes[state.range(1)];
  const BuiltIndex& b = Built(entries, type);
  std::size_t q = 0;
  for (auto _ : state) benchmark::DoNotOptimize(b.index.Search(b.queries[q++ % b.queries.size()].data(), 10));
  state.counters["build_s"] = b.build_s;
  state.counters["recall10"] = b.recall10;
  state.counters["bytes"] = b.index.BytesPerReference();
  state.SetLabel(type + ", " + std::to_string(entries) + " x 256");
}
BENCHMARK(BM_SearchTop10ByType)
    ->ArgsProduct({{10000, 100000}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace proca

BENCHMARK_MAIN();
