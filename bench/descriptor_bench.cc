// Encoding cost of the retrieval descriptors on a 512x384 image (the
// `small` preset's size) with random texture.
#include <filesystem>
#include <fstream>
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

// The scales on two threads, as a query is encoded.
void BM_DenseRootSift512x384TwoThreads(benchmark::State& state) {
  const GrayImage img = Noise(512, 384);
  const DescriptorOptions o;
  for (auto _ : state) {
    const std::vector<float> d = DenseRootSiftGrid(img, 4, o.densevlad.bin_sizes, 2);
    benchmark::DoNotOptimize(d.data());
  }
}
BENCHMARK(BM_DenseRootSift512x384TwoThreads)->Unit(benchmark::kMillisecond);

// A whole DenseVLAD query encoding (dense SIFT, word assignment, VLAD,
// PCA) with the default options, after learning from four noise images.
void BM_DenseVladEncode512x384(benchmark::State& state) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("proca-bench-densevlad-" + std::to_string(std::random_device{}()));
  std::filesystem::create_directories(dir);
  std::vector<std::filesystem::path> refs;
  for (int i = 0; i < 4; ++i) {
    const GrayImage g = Noise(512, 384);
    refs.push_back(dir / ("ref" + std::to_string(i) + ".pgm"));
    std::ofstream f(refs.back(), std::ios::binary);
    f << "P5\n512 384\n255\n";
    // Each image differs: shift the noise by i rows.
    const char* pixels = reinterpret_cast<const char*>(g.pixels.data());
    f.write(pixels + i * 512, static_cast<std::streamsize>(g.pixels.size()) - i * 512);
    f.write(pixels, i * 512);
  }
  DescriptorOptions o;
  o.pca_dimension = 4;
  std::vector<std::vector<float>> ref_codes;
  const std::unique_ptr<GlobalDescriptor> d = TrainGlobalDescriptor(o, refs, &ref_codes);
  const GrayImage query = Noise(512, 384);
  for (auto _ : state) {
    const std::vector<float> code = d->Encode(query);
    benchmark::DoNotOptimize(code.data());
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_DenseVladEncode512x384)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace proca
