// DenseVLAD (Torii et al., CVPR 2015), written here: upright SIFT on a
// dense grid at four cell sizes, RootSIFT, hard-assigned VLAD over a k-means
// vocabulary, signed square root and intra-normalisation, then
// PCA-whitening learned on the reference images.
#include <algorithm>
#include <cmath>
#include <random>

#include <faiss/Clustering.h>
#include <faiss/IndexFlat.h>
#include <nlohmann/json.hpp>

#include "core/input_error.h"
#include "core/json_fields.h"
#include "core/parallel_for.h"
#include "core/text_io.h"
#include "retrieval/dense_sift.h"
#include "retrieval/descriptor_methods.h"
#include "retrieval/float_matrix_io.h"
#include "retrieval/pca_whitening.h"

// The BLAS that FAISS links (Fortran interface, as FAISS itself calls it).
extern "C" int sgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k,
                      const float* alpha, const float* a, const int* lda, const float* b, const int* ldb,
                      const float* beta, float* c, const int* ldc);

namespace proca {
namespace {

constexpr int kSift = 128;

// Dense multi-scale RootSIFT of an image (rows of 128 floats), its scales
// on `options.threads` threads (one inside the reference encoders' loop).
std::vector<float> DenseRootSift(const GrayImage& image, const DescriptorOptions& options) {
  return DenseRootSiftGrid(image, options.densevlad.grid_step, options.densevlad.bin_sizes, options.threads,
                           options.densevlad.smoothing_magnif);
}

// Squared length of every word.
std::vector<float> WordNorms(const FloatMatrix& vocabulary) {
  std::vector<float> norms(vocabulary.rows, 0.f);
  for (std::size_t w = 0; w < vocabulary.rows; ++w) {
    const float* word = vocabulary.data.data() + w * vocabulary.cols;
    for (std::size_t c = 0; c < vocabulary.cols; ++c) norms[w] += word[c] * word[c];
  }
  return norms;
}

// The nearest word of every feature, argmin over words of |w|^2 - 2 f.w,
// from one matrix product per block of features. The blocks run on
// `threads` threads: the BLAS is single-threaded, and this product is most
// of a query's encoding.
std::vector<int> NearestWords(const std::vector<float>& features, const FloatMatrix& vocabulary,
                              const std::vector<float>& word_norms, int threads) {
  constexpr std::size_t kBlock = 1024;
  const std::size_t n = features.size() / kSift, k = vocabulary.rows;
  std::vector<int> label(n, 0);
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  ParallelFor(blocks, threads, [&](std::size_t b) {
    const std::size_t first = b * kBlock, rows = std::min(kBlock, n - first);
    std::vector<float> ip(rows * k);
    const int m = static_cast<int>(k), cols = static_cast<int>(rows), dim = kSift;
    const float one = 1, zero = 0;
    // Column-major k x rows: ip[r * k + w] = feature r . word w.
    sgemm_("T", "N", &m, &cols, &dim, &one, vocabulary.data.data(), &dim, features.data() + first * kSift, &dim, &zero,
           ip.data(), &m);
    for (std::size_t r = 0; r < rows; ++r) {
      const float* line = ip.data() + r * k;
      int best = 0;
      float best_d = word_norms[0] - 2 * line[0];
      for (std::size_t w = 1; w < k; ++w) {
        const float d = word_norms[w] - 2 * line[w];
        if (d < best_d) {
          best_d = d;
          best = static_cast<int>(w);
        }
      }
      label[first + r] = best;
    }
  });
  return label;
}

// The raw VLAD (words x 128, signed square root, intra-normalised, L2) of
// dense features against a vocabulary.
std::vector<float> RawVlad(const std::vector<float>& features, const FloatMatrix& vocabulary,
                           const std::vector<float>& word_norms, int threads, bool signed_sqrt) {
  const std::size_t n = features.size() / kSift, k = vocabulary.rows;
  std::vector<float> vlad(k * kSift, 0.f);
  const std::vector<int> label = NearestWords(features, vocabulary, word_norms, threads);
  // Residuals summed per word in feature order; each thread owns the words
  // w = t mod threads, so the sums do not depend on the threads.
  const std::size_t owners = static_cast<std::size_t>(std::max(1, threads));
  ParallelFor(owners, threads, [&](std::size_t t) {
    for (std::size_t i = 0; i < n; ++i) {
      const auto w = static_cast<std::size_t>(label[i]);
      if (w % owners != t) continue;
      for (int c = 0; c < kSift; ++c) vlad[w * kSift + c] += features[i * kSift + c] - vocabulary.data[w * kSift + c];
    }
  });
  if (signed_sqrt) {
    for (float& v : vlad) v = std::copysign(std::sqrt(std::abs(v)), v);
  }
  double total = 0;
  for (std::size_t w = 0; w < k; ++w) {  // intra-normalisation: each word's block to unit length
    double s = 0;
    for (int c = 0; c < kSift; ++c) s += static_cast<double>(vlad[w * kSift + c]) * vlad[w * kSift + c];
    s = std::sqrt(s);
    if (s > 0) {
      for (int c = 0; c < kSift; ++c) vlad[w * kSift + c] = static_cast<float>(vlad[w * kSift + c] / s);
      total += 1;
    }
  }
  if (total > 0) {
    const float scale = static_cast<float>(1.0 / std::sqrt(total));
    for (float& v : vlad) v *= scale;
  }
  return vlad;
}

class DenseVladDescriptor : public GlobalDescriptor {
 public:
  DenseVladDescriptor(const DescriptorOptions& options, FloatMatrix vocabulary, PcaWhitening pca)
      : options_(options),
        vocabulary_(std::move(vocabulary)),
        word_norms_(WordNorms(vocabulary_)),
        pca_(std::move(pca)) {}
  std::string Method() const override { return "densevlad"; }
  int Dimension() const override { return pca_.OutputDimension(); }

  std::vector<float> Encode(const GrayImage& image) const override {
    return pca_.Apply(
        RawVlad(DenseRootSift(image, options_), vocabulary_, word_norms_, options_.threads, options_.densevlad.signed_sqrt));
  }
  std::vector<float> Encode(const std::filesystem::path& image) const override {
    return Encode(ReadGrayImage(image, options_.densevlad.max_side));
  }
  std::vector<float> Encode(const ColorImage& image, std::vector<float>* shift_columns) const override {
    if (shift_columns) shift_columns->clear();
    return Encode(GrayImageOf(image, options_.densevlad.max_side));
  }

  void Save(const std::filesystem::path& dir) const override {
    std::filesystem::create_directories(dir);
    const nlohmann::json j = {{"method", "densevlad"},      {"max_side", options_.densevlad.max_side},
                              {"grid_step", options_.densevlad.grid_step},  {"bin_sizes", options_.densevlad.bin_sizes},
                              {"words", options_.densevlad.words},          {"pca_dimension", Dimension()},
                              {"whitening_shrinkage", options_.whitening_shrinkage},
                              {"smoothing_magnif", options_.densevlad.smoothing_magnif},
                              {"signed_sqrt", options_.densevlad.signed_sqrt}};
    WriteFloatMatrix(dir / "vocabulary.f32", vocabulary_);
    FloatMatrix mean{1, pca_.mean.size(), pca_.mean};
    WriteFloatMatrix(dir / "pca-mean.f32", mean);
    WriteFloatMatrix(dir / "pca-projection.f32", pca_.projection);
    WriteFileAtomically(dir / "descriptor.json", j.dump(2) + "\n");
  }

 private:
  DescriptorOptions options_;
  FloatMatrix vocabulary_;
  std::vector<float> word_norms_;
  PcaWhitening pca_;
};

void CheckDenseVlad(const DescriptorOptions& options, const OptionChecker& checker) {
  checker.Within("--max-side", options.densevlad.max_side, 16, 16384);
  checker.Within("--grid-step", options.densevlad.grid_step, 1, 256);
  checker.Within("--words", options.densevlad.words, 1, 65536);
  checker.Within("--pca-dimension", options.pca_dimension, 1, 1 << 20);
  if (!(options.densevlad.smoothing_magnif >= 0 && options.densevlad.smoothing_magnif <= 100)) {
    checker.Fail("--smoothing-magnif must be 0 (sigma = bin / 3) or a magnification up to 100");
  }
  if (options.densevlad.bin_sizes.empty()) checker.Fail("--bin-sizes needs at least one cell size");
  for (float b : options.densevlad.bin_sizes) {
    if (!std::isfinite(b) || b < 1 || b > 256) {
      checker.Fail("--bin-sizes " + std::to_string(b) + " is out of range (1 to 256 px)");
    }
  }
}

// Pass 1 learns the vocabulary by k-means on a sample of the references'
// dense features, pass 2 the PCA-whitening on their raw VLADs.
std::unique_ptr<GlobalDescriptor> TrainDenseVlad(const DescriptorOptions& options,
                                                 const std::vector<std::filesystem::path>& refs,
                                                 std::vector<std::vector<float>>* out, const EncodeProgress& progress) {
  // Pass 1: a fixed-seed sample of every image's dense features for k-means.
  const std::size_t per_image =
      std::max<std::size_t>(1, static_cast<std::size_t>(options.densevlad.max_training_descriptors) / refs.size());
  std::vector<std::vector<float>> samples(refs.size());
  ParallelEncode(
      refs.size(), options.threads,
      [&](std::size_t i) {
        const std::vector<float> f = DenseRootSift(ReadGrayImage(refs[i], options.densevlad.max_side), options);
        const std::size_t n = f.size() / 128;
        std::vector<std::size_t> pick(n);
        for (std::size_t k = 0; k < n; ++k) pick[k] = k;
        std::mt19937_64 rng(options.seed + i);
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
  if (n_train < static_cast<std::size_t>(options.densevlad.words)) {
    throw InputError("DenseVLAD: " + std::to_string(n_train) + " training features for " +
                     std::to_string(options.densevlad.words) + " words (images too small for the grid?)");
  }
  FloatMatrix vocabulary{static_cast<std::size_t>(options.densevlad.words), 128,
                         std::vector<float>(static_cast<std::size_t>(options.densevlad.words) * 128)};
  faiss::ClusteringParameters cp;
  cp.seed = static_cast<int>(options.seed);
  cp.niter = 25;
  cp.max_points_per_centroid = 100000;  // use every sampled feature
  faiss::Clustering clustering(128, options.densevlad.words, cp);
  faiss::IndexFlatL2 assign(128);
  clustering.train(static_cast<faiss::Index::idx_t>(n_train), train.data(), assign);
  std::copy(clustering.centroids.begin(), clustering.centroids.end(), vocabulary.data.begin());

  // Pass 2: raw VLADs of every reference, then the PCA learned on them.
  std::vector<std::vector<float>> raw(refs.size());
  const std::vector<float> word_norms = WordNorms(vocabulary);
  ParallelEncode(
      refs.size(), options.threads,
      [&](std::size_t i) {
        raw[i] = RawVlad(DenseRootSift(ReadGrayImage(refs[i], options.densevlad.max_side), options), vocabulary,
                         word_norms, options.threads, options.densevlad.signed_sqrt);
      },
      [&](std::size_t d, std::size_t n) {
        if (progress) progress((n + d) / 2, n);
      });
  PcaWhitening pca = PcaWhitening::Learn(raw, options.pca_dimension, options.whitening_shrinkage);
  out->clear();
  for (const std::vector<float>& r : raw) out->push_back(pca.Apply(r));
  return std::make_unique<DenseVladDescriptor>(options, std::move(vocabulary), std::move(pca));
}

std::unique_ptr<GlobalDescriptor> LoadDenseVlad(const std::filesystem::path& dir, const nlohmann::json& j) {
  DescriptorOptions options;
  options.method = "densevlad";
  options.densevlad.max_side = JsonInt(j.at("max_side"));
  options.densevlad.grid_step = JsonInt(j.at("grid_step"));
  options.densevlad.bin_sizes = JsonFloats(j.at("bin_sizes"));
  options.densevlad.words = JsonInt(j.at("words"));
  options.pca_dimension = JsonInt(j.at("pca_dimension"));
  options.whitening_shrinkage = j.at("whitening_shrinkage").get<double>();
  // Absent from indexes written before they were options: what those ran.
  options.densevlad.smoothing_magnif = j.value("smoothing_magnif", 0.0);
  options.densevlad.signed_sqrt = j.value("signed_sqrt", true);
  CheckDescriptorOptions(options, (dir / "descriptor.json").string());
  FloatMatrix vocabulary = ReadFloatMatrix(dir / "vocabulary.f32");
  PcaWhitening pca;
  pca.mean = ReadFloatMatrix(dir / "pca-mean.f32").data;
  pca.projection = ReadFloatMatrix(dir / "pca-projection.f32");
  if (vocabulary.cols != 128 || vocabulary.rows != static_cast<std::size_t>(options.densevlad.words) ||
      pca.projection.cols != vocabulary.rows * 128 || pca.mean.size() != pca.projection.cols) {
    throw InputError::InFile(dir.string(), "DenseVLAD parameter files disagree in size");
  }
  return std::make_unique<DenseVladDescriptor>(options, std::move(vocabulary), std::move(pca));
}

}  // namespace

const DescriptorMethod kDenseVladMethod = {"densevlad", CheckDenseVlad, TrainDenseVlad, LoadDenseVlad};

}  // namespace proca
