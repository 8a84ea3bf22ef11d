// PROCA's networks as torch::nn modules. Private to learning/: this
// header includes <torch/torch.h> (~26 s per translation unit), so only the
// .cc files that train or run the model include it.
#pragma once

#include <torch/torch.h>

#include "learning/proca_config.h"

namespace proca::nets {

// conv3x3 -> IN -> ReLU -> conv3x3 -> IN, plus the input.
struct ResidualBlockImpl : torch::nn::Module {
  explicit ResidualBlockImpl(int channels);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Sequential body{nullptr};
};
TORCH_MODULE(ResidualBlock);

// E^p and E^o: 7x7 conv -> two stride-2 convs with InstanceNorm -> residual
// blocks -> a (4 base) x H/4 x W/4 map.
struct SpatialEncoderImpl : torch::nn::Module {
  explicit SpatialEncoderImpl(const ProcaProfile& profile);
  torch::Tensor forward(const torch::Tensor& image);
  torch::nn::Sequential net{nullptr};
};
TORCH_MODULE(SpatialEncoder);

struct AppearanceCode {
  torch::Tensor mean, log_variance;
  torch::Tensor Sample() const;  // reparameterised
};

// E^a: the image with its tiled one-hot appearance domain (eq. 12) -> convs
// -> global pooling -> mean and log-variance of a low-dimensional code.
struct AppearanceEncoderImpl : torch::nn::Module {
  AppearanceEncoderImpl(const ProcaProfile& profile, int domains);
  AppearanceCode forward(const torch::Tensor& image, const torch::Tensor& domain_one_hot);
  torch::nn::Sequential convs{nullptr};
  torch::nn::Linear mean{nullptr}, log_variance{nullptr};
};
TORCH_MODULE(AppearanceEncoder);

// A residual block conditioned on a vector: after each normalised 3x3 conv
// the vector, tiled over the map, is concatenated and mixed in by a 1x1
// conv (as DRIT's generator does). Injected before the InstanceNorm, a
// spatially constant input would be subtracted away again.
struct ConditionedResidualBlockImpl : torch::nn::Module {
  ConditionedResidualBlockImpl(int channels, int condition);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& condition);
  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr}, mix1{nullptr}, mix2{nullptr};
  torch::nn::InstanceNorm2d norm1{nullptr}, norm2{nullptr};
};
TORCH_MODULE(ConditionedResidualBlock);

// G: [place; occlusion] maps -> fusion conv -> residual blocks conditioned on
// an MLP of [appearance code; domain one-hot] -> transposed convs -> tanh.
// The decoder normalises over whole layers (LayerNorm, as DRIT): an
// InstanceNorm there would erase each image's colour balance.
// Inputs that a variant does not have are left undefined.
struct GeneratorImpl : torch::nn::Module {
  GeneratorImpl(const ProcaProfile& profile, bool with_occlusion, int condition_inputs);
  torch::Tensor forward(const torch::Tensor& place, const torch::Tensor& occlusion,
                        const torch::Tensor& condition);
  bool with_occlusion;
  int condition_inputs, block_condition;
  torch::nn::Sequential fusion{nullptr}, mlp{nullptr}, decoder{nullptr};
  std::vector<ConditionedResidualBlock> blocks;
};
TORCH_MODULE(Generator);

struct DiscriminatorOutput {
  torch::Tensor real_logits;   // patch map of real/fake logits
  torch::Tensor class_logits;  // per image, one per appearance domain (undefined without a classifier)
};

// Image discriminator: stride-2 4x4 convs with LeakyReLU, a 1-channel patch
// head and, for D with the auxiliary classifier of eq. 14, a domain head.
struct ImageDiscriminatorImpl : torch::nn::Module {
  ImageDiscriminatorImpl(const ProcaProfile& profile, int classes);
  DiscriminatorOutput forward(const torch::Tensor& image);
  torch::nn::Sequential trunk{nullptr};
  torch::nn::Conv2d patch{nullptr};
  torch::nn::Linear classifier{nullptr};
};
TORCH_MODULE(ImageDiscriminator);

// The occlusion discriminators: PatchGANs on the image and on 2x, 4x, ...
// downsampled copies. Returns one logit map per scale.
struct MultiScaleDiscriminatorImpl : torch::nn::Module {
  explicit MultiScaleDiscriminatorImpl(const ProcaProfile& profile);
  std::vector<torch::Tensor> forward(const torch::Tensor& image);
  std::vector<ImageDiscriminator> scales;
};
TORCH_MODULE(MultiScaleDiscriminator);

// D_p: tells the domain (appearance x occlusion) from a place code.
struct PlaceDiscriminatorImpl : torch::nn::Module {
  PlaceDiscriminatorImpl(const ProcaProfile& profile, int classes);
  torch::Tensor forward(const torch::Tensor& place);
  torch::nn::Sequential net{nullptr};
  torch::nn::Linear classifier{nullptr};
};
TORCH_MODULE(PlaceDiscriminator);

// 90 degrees clockwise in the image plane (the paper's f), and its inverse.
torch::Tensor RotateClockwise(const torch::Tensor& images);
torch::Tensor RotateCounterClockwise(const torch::Tensor& images);

// Every network of one model, built for a spec; absent parts stay null.
struct ProcaNetworks {
  explicit ProcaNetworks(const ProcaModelSpec& spec);

  SpatialEncoder place{nullptr}, occlusion{nullptr};
  AppearanceEncoder appearance{nullptr};
  Generator generator{nullptr};
  ImageDiscriminator image_discriminator{nullptr};  // appearance adversarial + classifier
  MultiScaleDiscriminator occluded_discriminator{nullptr}, clear_discriminator{nullptr};
  PlaceDiscriminator place_discriminator{nullptr};
  torch::nn::Conv2d place_head{nullptr};  // 1x1, place code -> compact descriptor

  // (name, module) of every network present, in a fixed order.
  std::vector<std::pair<std::string, std::shared_ptr<torch::nn::Module>>> Named() const;
  std::vector<torch::Tensor> EncoderGeneratorParameters() const;
  std::vector<torch::Tensor> ImageDiscriminatorParameters() const;
};

// Images as a float tensor in [-1, 1], N x 3 x S x S.
torch::Tensor ImagesToTensor(const std::vector<const std::uint8_t*>& rgb, int size);

}  // namespace proca::nets
