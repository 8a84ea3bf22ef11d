// The concrete descriptor methods behind global_descriptor.h. Private to
// proca_retrieval.
#pragma once

#include <memory>

#include <nlohmann/json_fwd.hpp>

#include "retrieval/global_descriptor.h"
#include "retrieval/pca_whitening.h"

namespace proca {

std::unique_ptr<GlobalDescriptor> MakeTinyDescriptor(const DescriptorOptions& options);

// Dense multi-scale RootSIFT of an image (rows of 128 floats).
std::vector<float> DenseRootSift(const GrayImage& image, const DescriptorOptions& options);

std::unique_ptr<GlobalDescriptor> MakeDenseVladDescriptor(const DescriptorOptions& options, FloatMatrix vocabulary,
                                                          PcaWhitening pca);
// The raw VLAD (words x 128, signed square root, intra-normalised, L2) of
// dense features against a vocabulary.
std::vector<float> RawVlad(const std::vector<float>& features, const FloatMatrix& vocabulary);

}  // namespace proca

namespace proca {

// PROCA place codes from a trained run (options.model).
std::unique_ptr<GlobalDescriptor> TrainProcaDescriptor(const DescriptorOptions& options,
                                                       const std::vector<std::filesystem::path>& references,
                                                       std::vector<std::vector<float>>* reference_descriptors,
                                                       const EncodeProgress& progress);
// From a descriptor folder whose descriptor.json is `description`.
std::unique_ptr<GlobalDescriptor> LoadProcaDescriptor(const std::filesystem::path& dir,
                                                      const nlohmann::json& description);

}  // namespace proca
