// Inference with a trained PROCA run: images to place codes (and, for the
// similarity figures, appearance and occlusion codes; for `proca translate`,
// the generator's translations). Eval mode, no gradients. No LibTorch in
// this header.
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include "learning/proca_config.h"
#include "learning/training_data.h"

namespace proca {

class PlaceEncoder {
 public:
  // `run` is a run folder (its selected checkpoint, or its newest when it
  // does not select: ModelCheckpoint) or a checkpoint file. Throws InputError for a missing or unreadable checkpoint.
  static std::unique_ptr<PlaceEncoder> Load(const std::filesystem::path& run, int threads = 2);
  ~PlaceEncoder();

  const ProcaModelSpec& Spec() const;
  const std::filesystem::path& Checkpoint() const;
  // Shape of the place code of a PreparePlace image: Channels() x Size() x Size().
  int Channels() const;
  int Size() const;

  // Test images are resized straight to a square, as the paper does: to the
  // crop size for the appearance and occlusion encoders and the generator,
  // to the place input size (Spec().PlaceInput()) for place codes.
  RgbImage Prepare(const std::filesystem::path& image) const;
  RgbImage PreparePlace(const std::filesystem::path& image) const;
  // Place codes, channel-major, Channels() * (side / 4)^2 floats each for
  // images of one side (Size() for PreparePlace images).
  std::vector<std::vector<float>> Encode(const std::vector<RgbImage>& images) const;
  // The learned place head's output (Spec().place_head_channels x Size() x
  // Size() floats each, L2-normalised); throws InputError without a head.
  std::vector<std::vector<float>> EncodeHead(const std::vector<RgbImage>& images) const;
  // The mean appearance code for images of appearance domain `domain`
  // (empty vectors when the variant has no appearance encoder).
  std::vector<std::vector<float>> EncodeAppearance(const std::vector<RgbImage>& images, int domain) const;
  // Occlusion maps (empty when the variant has no occlusion encoder).
  std::vector<std::vector<float>> EncodeOcclusion(const std::vector<RgbImage>& images) const;
  // The generator's image of scenes[i]'s place code in the appearance (and
  // occlusion) of styles[i], whose appearance domain is style_domains[i] —
  // the cross translation of training, with the appearance code's mean.
  // Throws InputError for the "all" variant, which does not translate.
  std::vector<RgbImage> Translate(const std::vector<RgbImage>& scenes, const std::vector<RgbImage>& styles,
                                  const std::vector<int>& style_domains) const;

 private:
  struct Impl;
  explicit PlaceEncoder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace proca
