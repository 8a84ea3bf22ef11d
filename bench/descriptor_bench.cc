// Encoding cost of the retrieval descriptors on a 512x384 image (the
// `small` preset's size) with random texture.
#include <random>

#include <benchmark/benchmark.h>

#include "retrieval/dense_sift.h"
#include "retrieval/global_descriptor.h"

namespace proca {
namespace {

GrayImage Noise(int w, int h) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> u(0, 255);
  GrayImage g{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w * h))};
  for (std::uint8_t& p : g.pixels) p = static_cast<std::uint8_t>(u(rng));
  return g;
}

void BM_DenseRootSift512x384(benchmark::State& state) {
  const GrayImage img = Noise(512, 384);
  const DescriptorOptions o;
  std::size_t n = 0;
  for (auto _ : state) {
    const std::vector<float> d = DenseRootSiftGrid(img, static_cast<int>(state.range(0)), o.densevlad.bin_sizes);
    n = d.size() / 128;
    benchmark::DoNotOptimize(d.data());
  }
  state.SetLabel(std::to_string(n) + " descriptors, step " + std::to_string(state.range(0)));
}
BENCHMARK(BM_DenseRootSift512x384)->Arg(4)->Arg(6)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace proca
