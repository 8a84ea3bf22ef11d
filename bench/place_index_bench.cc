// Top-k search cost against the database size, descriptor size and index
// type, with random unit vectors (the cost of a flat inner-product index
// does not depend on the content; random data is the approximate types'
// worst case for recall, not for speed).
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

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
  state.SetLabel(std::to_string(entries) + " entries x " + std::to_string(d) + " floats");
}
BENCHMARK(BM_ExactSearchTop10)
    ->ArgsProduct({{1000, 10000, 100000}, {256, 2048}})
    ->Unit(benchmark::kMillisecond);

void BM_ExactSearchTop10SameCamera(benchmark::State& state) {
  const int entries = static_cast<int>(state.range(0)), d = 256;
  std::mt19937 rng(2);
  PlaceIndex index(d);
  for (int i = 0; i < entries; ++i) index.Add("r" + std::to_string(i), i % 2 ? "c1" : "c0", RandomUnit(rng, d).data());
  const std::vector<float> q = RandomUnit(rng, d);
  for (auto _ : state) benchmark::DoNotOptimize(index.Search(q.data(), 10, "c1"));
}
BENCHMARK(BM_ExactSearchTop10SameCamera)->Arg(100000)->Unit(benchmark::kMillisecond);

// Every index type on the same random database (build time excluded; the
// label carries the index's bytes per entry).
void BM_SearchTop10ByType(benchmark::State& state) {
  static const char* kTypes[] = {"flat", "flat16", "hnsw", "ivfpq"};
  const int entries = static_cast<int>(state.range(0)), d = 256;
  PlaceIndexOptions o;
  o.type = kTypes[state.range(1)];
  std::mt19937 rng(3);
  PlaceIndex index(d, o);
  for (int i = 0; i < entries; ++i) index.Add("r" + std::to_string(i), i % 2 ? "c1" : "c0", RandomUnit(rng, d).data());
  index.Finish();
  const std::vector<float> q = RandomUnit(rng, d);
  for (auto _ : state) benchmark::DoNotOptimize(index.Search(q.data(), 10));
  state.SetLabel(o.type + ", " + std::to_string(entries) + " x " + std::to_string(d) + ", " +
                 std::to_string(static_cast<int>(index.BytesPerReference())) + " B/entry");
}
BENCHMARK(BM_SearchTop10ByType)
    ->ArgsProduct({{10000, 100000}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace proca

BENCHMARK_MAIN();
