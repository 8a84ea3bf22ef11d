#include "retrieval/global_descriptor.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <mutex>
#include <random>
#include <thread>

#include <faiss/Clustering.h>
#include <faiss/IndexFlat.h>
#include <nlohmann/json.hpp>

#include "core/input_error.h"
#include "retrieval/descriptor_methods.h"

namespace proca {
namespace {

// Runs work(i) for i in [0, n) on `threads` threads; the first exception
// (an unreadable image, say) is rethrown after all stop.
void ParallelFor(std::size_t n, int threads, const std::function<void(std::size_t)>& work,
                 const EncodeProgress& progress) {
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex mutex;
  std::exception_ptr error;
  auto loop = [&] {
    for (std::size_t i; (i = next++) < n;) {
      try {
        work(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        next = n;
      }
      const std::size_t d = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(mutex);
        progress(std::min(d, n), n);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::max(1, threads); ++t) pool.emplace_back(loop);
  loop();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

std::unique_ptr<GlobalDescriptor> TrainDenseVlad(const DescriptorOptions& o, const std::vector<std::filesystem::path>& refs,
                                                 std::vector<std::vector<float>>* out, const EncodeProgress& progress) {
  // Pass 1: a fixed-seed sample of every image's dense features for k-means.
  const std::size_t per_image =
      std::max<std::size_t>(1, static_cast<std::size_t>(o.max_training_descriptors) / refs.size());
  std::vector<std::vector<float>> samples(refs.size());
  ParallelFor(
      refs.size(), o.threads,
      [&](std::size_t i) {
        const std::vector<float> f = DenseRootSift(ReadGrayImage(refs[i], o.max_side), o);
        const std::size_t n = f.size() / 128;
        std::vector<std::size_t> pick(n);
        for (std::size_t k = 0; k < n; ++k) pick[k] = k;
        std::mt19937_64 rng(o.seed + i);
        std::shuffle(pick.begin(), pick.end(), rng);
        pick.resize(std::min(n, per_image));
        std::sort(pick.begin(), pick.end());
        for (std::size_t k : pick) samples[i].insert(samples[i].end(), f.begin() + k * 128, f.begin() + (k + 1) * 128);
      },
      [&](std::size_t d, std::size_t n) {
        if (progress) progress(d / 2, n);
      });
  std::vector<float> train;
  for (const std::vector<float>& s : samples) train.insert(train.end(), s.begin(), s.end());
  const std::size_t n_train = train.size() / 128;
  if (n_train < static_cast<std::size_t>(o.words)) {
    throw InputError("DenseVLAD: " + std::to_string(n_train) + " training features for " + std::to_string(o.words) +
                     " words (images too small for the grid?)");
  }
  FloatMatrix vocabulary{static_cast<std::size_t>(o.words), 128, std::vector<float>(static_cast<std::size_t>(o.words) * 128)};
  faiss::ClusteringParameters cp;
  cp.seed = static_cast<int>(o.seed);
  cp.niter = 25;
  cp.max_points_per_centroid = 100000;  // use every sampled feature
  faiss::Clustering clustering(128, o.words, cp);
  faiss::IndexFlatL2 assign(128);
  clustering.train(static_cast<faiss::Index::idx_t>(n_train), train.data(), assign);
  std::copy(clustering.centroids.begin(), clustering.centroids.end(), vocabulary.data.begin());

  // Pass 2: raw VLADs of every reference, then the PCA learned on them.
  std::vector<std::vector<float>> raw(refs.size());
  ParallelFor(
      refs.size(), o.threads,
      [&](std::size_t i) { raw[i] = RawVlad(DenseRootSift(ReadGrayImage(refs[i], o.max_side), o), vocabulary); },
      [&](std::size_t d, std::size_t n) {
        if (progress) progress((n + d) / 2, n);
      });
  PcaWhitening pca = PcaWhitening::Learn(raw, o.pca_dimension, o.whitening_shrinkage);
  out->clear();
  for (const std::vector<float>& r : raw) out->push_back(pca.Apply(r));
  return MakeDenseVladDescriptor(o, std::move(vocabulary), std::move(pca));
}

}  // namespace

std::string KnownRetrievalMethods() { return "tiny, densevlad, proca"; }

void CheckDescriptorOptions(const DescriptorOptions& o, const std::string& origin) {
  const auto fail = [&](const std::string& what) {
    throw InputError(origin.empty() ? what : origin + ": " + what);
  };
  const auto within = [&](const char* name, long long v, long long lo, long long hi) {
    if (v < lo || v > hi) {
      fail(std::string(name) + " " + std::to_string(v) + " is out of range (" + std::to_string(lo) + " to " +
           std::to_string(hi) + ")");
    }
  };
  within("--encode-threads", o.threads, 1, 1024);
  if (o.method == "tiny") {
    within("--tiny-width", o.tiny_width, 1, 4096);
    within("--tiny-height", o.tiny_height, 1, 4096);
    within("--tiny-patch", o.tiny_patch, 1, std::max(o.tiny_width, o.tiny_height));
  } else if (o.method == "densevlad") {
    within("--max-side", o.max_side, 16, 16384);
    within("--grid-step", o.grid_step, 1, 256);
    within("--words", o.words, 1, 65536);
    within("--pca-dimension", o.pca_dimension, 1, 1 << 20);
    if (o.bin_sizes.empty()) fail("--bin-sizes needs at least one cell size");
    for (float b : o.bin_sizes) {
      if (!std::isfinite(b) || b < 1 || b > 256) fail("--bin-sizes " + std::to_string(b) + " is out of range (1 to 256 px)");
    }
  } else if (o.method == "proca") {
    within("--proca-grid", o.proca_grid, 0, 1024);
    if (o.proca_input != 0) {
      within("--proca-input", o.proca_input, 16, 4096);
      if (o.proca_input % 4 != 0) fail("--proca-input " + std::to_string(o.proca_input) + " is not a multiple of 4");
    }
    within("--pca-dimension", o.pca_dimension, 1, 1 << 20);
  }
  if (!std::isfinite(o.whitening_shrinkage) || o.whitening_shrinkage < 0) {
    fail("--whitening-shrinkage must be finite and >= 0");
  }
}

std::unique_ptr<GlobalDescriptor> TrainGlobalDescriptor(const DescriptorOptions& o,
                                                        const std::vector<std::filesystem::path>& refs,
                                                        std::vector<std::vector<float>>* out,
                                                        const EncodeProgress& progress) {
  if (refs.empty()) throw InputError("no reference images to encode");
  CheckDescriptorOptions(o, "");
  if (o.method == "tiny") {
    auto d = MakeTinyDescriptor(o);
    out->assign(refs.size(), {});
    ParallelFor(refs.size(), o.threads, [&](std::size_t i) { (*out)[i] = d->Encode(refs[i]); }, progress);
    return d;
  }
  if (o.method == "densevlad") return TrainDenseVlad(o, refs, out, progress);
  if (o.method == "proca") return TrainProcaDescriptor(o, refs, out, progress);
  throw InputError("unknown retrieval method '" + o.method + "' (known: " + KnownRetrievalMethods() + ")");
}

std::unique_ptr<GlobalDescriptor> LoadGlobalDescriptor(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "descriptor.json";
  std::ifstream in(file);
  if (!in) throw InputError::InFile(file.string(), "cannot open");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("method")) throw InputError::InFile(file.string(), "not a descriptor description");
  DescriptorOptions o;
  try {
    o.method = j.at("method").get<std::string>();
    if (o.method == "tiny") {
      o.tiny_width = j.at("tiny_width").get<int>();
      o.tiny_height = j.at("tiny_height").get<int>();
      o.tiny_patch = j.at("tiny_patch").get<int>();
      CheckDescriptorOptions(o, file.string());
      return MakeTinyDescriptor(o);
    }
    if (o.method == "densevlad") {
      o.max_side = j.at("max_side").get<int>();
      o.grid_step = j.at("grid_step").get<int>();
      o.bin_sizes = j.at("bin_sizes").get<std::vector<float>>();
      o.words = j.at("words").get<int>();
      o.pca_dimension = j.at("pca_dimension").get<int>();
      o.whitening_shrinkage = j.at("whitening_shrinkage").get<double>();
      CheckDescriptorOptions(o, file.string());
      FloatMatrix vocabulary = ReadFloatMatrix(dir / "vocabulary.f32");
      PcaWhitening pca;
      pca.mean = ReadFloatMatrix(dir / "pca-mean.f32").data;
      pca.projection = ReadFloatMatrix(dir / "pca-projection.f32");
      if (vocabulary.cols != 128 || vocabulary.rows != static_cast<std::size_t>(o.words) ||
          pca.projection.cols != vocabulary.rows * 128 || pca.mean.size() != pca.projection.cols) {
        throw InputError::InFile(dir.string(), "DenseVLAD parameter files disagree in size");
      }
      return MakeDenseVladDescriptor(o, std::move(vocabulary), std::move(pca));
    }
    if (o.method == "proca") return LoadProcaDescriptor(dir, j);
  } catch (const nlohmann::json::exception& e) {
    throw InputError::InFile(file.string(), std::string("bad field: ") + e.what());
  }
  throw InputError::InFile(file.string(), "unknown retrieval method '" + o.method + "'");
}

}  // namespace proca
