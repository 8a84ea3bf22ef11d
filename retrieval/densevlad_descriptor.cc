// DenseVLAD (Torii et al., CVPR 2015), written here: upright SIFT on a
// dense grid at four cell sizes, RootSIFT, hard-assigned VLAD over a k-means
// vocabulary, signed square root and intra-normalisation, then
// PCA-whitening learned on the reference images.
#include <cmath>

#include <faiss/IndexFlat.h>
#include <nlohmann/json.hpp>

#include "core/input_error.h"
#include "core/text_io.h"
#include "retrieval/dense_sift.h"
#include "retrieval/descriptor_methods.h"

namespace proca {
namespace {

constexpr int kSift = 128;

class DenseVladDescriptor : public GlobalDescriptor {
 public:
  DenseVladDescriptor(const DescriptorOptions& o, FloatMatrix vocabulary, PcaWhitening pca)
      : o_(o), vocabulary_(std::move(vocabulary)), pca_(std::move(pca)) {}
  std::string Method() const override { return "densevlad"; }
  int Dimension() const override { return pca_.OutputDimension(); }

  std::vector<float> Encode(const GrayImage& image) const override {
    return pca_.Apply(RawVlad(DenseRootSift(image, o_), vocabulary_));
  }
  std::vector<float> Encode(const std::filesystem::path& image) const override {
    return Encode(ReadGrayImage(image, o_.max_side));
  }

  void Save(const std::filesystem::path& dir) const override {
    std::filesystem::create_directories(dir);
    const nlohmann::json j = {{"method", "densevlad"},      {"max_side", o_.max_side},
                              {"grid_step", o_.grid_step},  {"bin_sizes", o_.bin_sizes},
                              {"words", o_.words},          {"pca_dimension", Dimension()},
                              {"whitening_shrinkage", o_.whitening_shrinkage}};
    WriteFloatMatrix(dir / "vocabulary.f32", vocabulary_);
    FloatMatrix mean{1, pca_.mean.size(), pca_.mean};
    WriteFloatMatrix(dir / "pca-mean.f32", mean);
    WriteFloatMatrix(dir / "pca-projection.f32", pca_.projection);
    WriteFileAtomically(dir / "descriptor.json", j.dump(2) + "\n");
  }

 private:
  DescriptorOptions o_;
  FloatMatrix vocabulary_;
  PcaWhitening pca_;
};

}  // namespace

std::vector<float> DenseRootSift(const GrayImage& image, const DescriptorOptions& o) {
  return DenseRootSiftGrid(image, o.grid_step, o.bin_sizes);
}

std::vector<float> RawVlad(const std::vector<float>& features, const FloatMatrix& vocabulary) {
  const std::size_t n = features.size() / kSift, k = vocabulary.rows;
  std::vector<float> vlad(k * kSift, 0.f);
  if (n > 0) {
    faiss::IndexFlatL2 words(kSift);
    words.add(static_cast<faiss::Index::idx_t>(k), vocabulary.data.data());
    std::vector<float> dist(n);
    std::vector<faiss::Index::idx_t> label(n);
    words.search(static_cast<faiss::Index::idx_t>(n), features.data(), 1, dist.data(), label.data());
    for (std::size_t i = 0; i < n; ++i) {
      const auto w = static_cast<std::size_t>(label[i]);
      for (int c = 0; c < kSift; ++c) {
        vlad[w * kSift + c] += features[i * kSift + c] - vocabulary.data[w * kSift + c];
      }
    }
  }
  for (float& v : vlad) v = std::copysign(std::sqrt(std::abs(v)), v);  // signed square root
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

std::unique_ptr<GlobalDescriptor> MakeDenseVladDescriptor(const DescriptorOptions& options, FloatMatrix vocabulary,
                                                          PcaWhitening pca) {
  return std::make_unique<DenseVladDescriptor>(options, std::move(vocabulary), std::move(pca));
}

}  // namespace proca
