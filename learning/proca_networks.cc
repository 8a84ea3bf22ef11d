#include "learning/proca_networks.h"

#include <algorithm>

namespace proca::nets {

namespace nn = torch::nn;
namespace F = torch::nn::functional;

namespace {

nn::Conv2d Conv(int in, int out, int kernel, int stride, int padding) {
  return nn::Conv2d(nn::Conv2dOptions(in, out, kernel).stride(stride).padding(padding));
}

nn::LeakyReLU Leaky() { return nn::LeakyReLU(nn::LeakyReLUOptions().negative_slope(0.2)); }

nn::InstanceNorm2d Norm(int channels) { return nn::InstanceNorm2d(nn::InstanceNorm2dOptions(channels)); }

// Normalisation over channels and space together, with a per-channel affine.
nn::GroupNorm LayerNorm(int channels) { return nn::GroupNorm(nn::GroupNormOptions(1, channels)); }

}  // namespace

ResidualBlockImpl::ResidualBlockImpl(int c) {
  body = register_module("body", nn::Sequential(nn::ReflectionPad2d(1), Conv(c, c, 3, 1, 0), Norm(c),
                                                nn::ReLU(), nn::ReflectionPad2d(1), Conv(c, c, 3, 1, 0),
                                                Norm(c)));
}

torch::Tensor ResidualBlockImpl::forward(const torch::Tensor& x) { return x + body->forward(x); }

SpatialEncoderImpl::SpatialEncoderImpl(const ProcaProfile& p) {
  const int b = p.base_channels;
  nn::Sequential s(nn::ReflectionPad2d(3), Conv(3, b, 7, 1, 0), Norm(b), nn::ReLU(),
                   Conv(b, 2 * b, 3, 2, 1), Norm(2 * b), nn::ReLU(),
                   Conv(2 * b, 4 * b, 3, 2, 1), Norm(4 * b), nn::ReLU());
  for (int i = 0; i < p.residual_blocks; ++i) s->push_back(ResidualBlock(4 * b));
  net = register_module("net", s);
}

torch::Tensor SpatialEncoderImpl::forward(const torch::Tensor& image) { return net->forward(image); }

torch::Tensor AppearanceCode::Sample() const {
  return mean + torch::randn_like(mean) * torch::exp(0.5 * log_variance);
}

AppearanceEncoderImpl::AppearanceEncoderImpl(const ProcaProfile& p, int domains) {
  const int b = p.base_channels;
  convs = register_module(
      "convs", nn::Sequential(nn::ReflectionPad2d(3), Conv(3 + domains, b, 7, 1, 0), nn::ReLU(),
                              Conv(b, 2 * b, 4, 2, 1), nn::ReLU(), Conv(2 * b, 4 * b, 4, 2, 1), nn::ReLU(),
                              Conv(4 * b, 4 * b, 4, 2, 1), nn::ReLU(), Conv(4 * b, 4 * b, 4, 2, 1), nn::ReLU(),
                              nn::AdaptiveAvgPool2d(nn::AdaptiveAvgPool2dOptions(1)), nn::Flatten()));
  mean = register_module("mean", nn::Linear(4 * b, p.appearance_dim));
  log_variance = register_module("log_variance", nn::Linear(4 * b, p.appearance_dim));
}

AppearanceCode AppearanceEncoderImpl::forward(const torch::Tensor& image, const torch::Tensor& one_hot) {
  const auto sizes = image.sizes();
  const torch::Tensor tiled =
      one_hot.view({sizes[0], one_hot.size(1), 1, 1}).expand({sizes[0], one_hot.size(1), sizes[2], sizes[3]});
  const torch::Tensor h = convs->forward(torch::cat({image, tiled}, 1));
  return {mean->forward(h), log_variance->forward(h)};
}

ConditionedResidualBlockImpl::ConditionedResidualBlockImpl(int c, int condition) {
  conv1 = register_module("conv1", Conv(c, c, 3, 1, 1));
  conv2 = register_module("conv2", Conv(c, c, 3, 1, 1));
  if (condition > 0) {
    mix1 = register_module("mix1", Conv(c + condition, c, 1, 1, 0));
    mix2 = register_module("mix2", Conv(c + condition, c, 1, 1, 0));
  }
  norm1 = register_module("norm1", Norm(c));
  norm2 = register_module("norm2", Norm(c));
}

torch::Tensor ConditionedResidualBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& condition) {
  const auto mix = [&](nn::Conv2d& m, const torch::Tensor& h) {
    if (!condition.defined()) return h;
    const torch::Tensor tiled = condition.view({h.size(0), condition.size(1), 1, 1})
                                    .expand({h.size(0), condition.size(1), h.size(2), h.size(3)});
    return m->forward(torch::cat({h, tiled}, 1));
  };
  torch::Tensor h = torch::relu(mix(mix1, norm1->forward(conv1->forward(x))));
  h = mix(mix2, norm2->forward(conv2->forward(h)));
  return x + h;
}

GeneratorImpl::GeneratorImpl(const ProcaProfile& p, bool occlusion, int condition)
    : with_occlusion(occlusion), condition_inputs(condition) {
  const int c = p.PlaceChannels(), b = p.base_channels;
  block_condition = condition > 0 ? c : 0;
  fusion = register_module("fusion", nn::Sequential(Conv(occlusion ? 2 * c : c, c, 3, 1, 1), Norm(c), nn::ReLU()));
  if (condition > 0) {
    mlp = register_module("mlp", nn::Sequential(nn::Linear(condition, c), nn::ReLU(), nn::Linear(c, c), nn::ReLU(),
                                                nn::Linear(c, c * p.residual_blocks)));
  }
  for (int i = 0; i < p.residual_blocks; ++i) {
    blocks.push_back(register_module("block" + std::to_string(i), ConditionedResidualBlock(c, block_condition)));
  }
  decoder = register_module(
      "decoder",
      nn::Sequential(
          nn::ConvTranspose2d(nn::ConvTranspose2dOptions(c, 2 * b, 3).stride(2).padding(1).output_padding(1)),
          LayerNorm(2 * b), nn::ReLU(),
          nn::ConvTranspose2d(nn::ConvTranspose2dOptions(2 * b, b, 3).stride(2).padding(1).output_padding(1)),
          LayerNorm(b), nn::ReLU(), nn::ConvTranspose2d(nn::ConvTranspose2dOptions(b, 3, 1)), nn::Tanh()));
}

torch::Tensor GeneratorImpl::forward(const torch::Tensor& place, const torch::Tensor& occlusion,
                                     const torch::Tensor& condition) {
  torch::Tensor h = fusion->forward(with_occlusion ? torch::cat({place, occlusion}, 1) : place);
  std::vector<torch::Tensor> per_block;
  if (condition_inputs > 0) per_block = mlp->forward(condition).chunk(static_cast<int64_t>(blocks.size()), 1);
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    h = blocks[i]->forward(h, per_block.empty() ? torch::Tensor() : per_block[i]);
  }
  return decoder->forward(h);
}

ImageDiscriminatorImpl::ImageDiscriminatorImpl(const ProcaProfile& p, int classes) {
  const int b = p.base_channels, cap = 8 * b;
  nn::Sequential s(Conv(3, b, 4, 2, 1), Leaky());
  int c = b;
  for (int i = 1; i < p.discriminator_layers; ++i) {
    const int next = std::min(2 * c, cap);
    s->push_back(Conv(c, next, 4, 2, 1));
    s->push_back(Leaky());
    c = next;
  }
  trunk = register_module("trunk", s);
  patch = register_module("patch", Conv(c, 1, 1, 1, 0));
  if (classes > 0) classifier = register_module("classifier", nn::Linear(c, classes));
}

DiscriminatorOutput ImageDiscriminatorImpl::forward(const torch::Tensor& image) {
  const torch::Tensor h = trunk->forward(image);
  DiscriminatorOutput out;
  out.real_logits = patch->forward(h);
  if (classifier) out.class_logits = classifier->forward(h.mean({2, 3}));
  return out;
}

MultiScaleDiscriminatorImpl::MultiScaleDiscriminatorImpl(const ProcaProfile& p) {
  for (int i = 0; i < p.discriminator_scales; ++i) {
    scales.push_back(register_module("scale" + std::to_string(i), ImageDiscriminator(p, 0)));
  }
}

std::vector<torch::Tensor> MultiScaleDiscriminatorImpl::forward(const torch::Tensor& image) {
  std::vector<torch::Tensor> out;
  torch::Tensor x = image;
  for (std::size_t i = 0; i < scales.size(); ++i) {
    if (i > 0) x = F::avg_pool2d(x, F::AvgPool2dFuncOptions(3).stride(2).padding(1).count_include_pad(false));
    out.push_back(scales[i]->forward(x).real_logits);
  }
  return out;
}

PlaceDiscriminatorImpl::PlaceDiscriminatorImpl(const ProcaProfile& p, int classes) {
  const int c = p.PlaceChannels();
  net = register_module("net", nn::Sequential(Conv(c, c, 4, 2, 1), Leaky(), Conv(c, c, 4, 2, 1), Leaky(),
                                              Conv(c, c, 4, 2, 1), Leaky()));
  classifier = register_module("classifier", nn::Linear(c, classes));
}

torch::Tensor PlaceDiscriminatorImpl::forward(const torch::Tensor& place) {
  return classifier->forward(net->forward(place).mean({2, 3}));
}

torch::Tensor RotateClockwise(const torch::Tensor& images) { return torch::rot90(images, 3, {2, 3}); }
torch::Tensor RotateCounterClockwise(const torch::Tensor& images) { return torch::rot90(images, 1, {2, 3}); }

ProcaNetworks::ProcaNetworks(const ProcaModelSpec& spec) {
  const ProcaProfile& p = spec.profile;
  const ProcaParts& parts = spec.parts;
  const int k = spec.Appearances();
  place = SpatialEncoder(p);
  if (parts.occlusion) occlusion = SpatialEncoder(p);
  if (parts.appearance) appearance = AppearanceEncoder(p, k);
  const int condition = parts.appearance ? k + p.appearance_dim : (parts.translation ? k : 0);
  generator = Generator(p, parts.occlusion, condition);
  if (parts.appearance) image_discriminator = ImageDiscriminator(p, k);
  if (parts.occlusion) {
    occluded_discriminator = MultiScaleDiscriminator(p);
    clear_discriminator = MultiScaleDiscriminator(p);
  }
  if (parts.translation) place_discriminator = PlaceDiscriminator(p, spec.PlaceClasses());
  if (spec.place_head_channels > 0) {
    place_head = torch::nn::Conv2d(torch::nn::Conv2dOptions(p.PlaceChannels(), spec.place_head_channels, 1));
  }
}

std::vector<std::pair<std::string, std::shared_ptr<torch::nn::Module>>> ProcaNetworks::Named() const {
  std::vector<std::pair<std::string, std::shared_ptr<torch::nn::Module>>> out;
  const auto add = [&](const char* name, std::shared_ptr<torch::nn::Module> m) {
    if (m) out.emplace_back(name, std::move(m));
  };
  add("place_encoder", place.ptr());
  add("occlusion_encoder", occlusion ? occlusion.ptr() : nullptr);
  add("appearance_encoder", appearance ? appearance.ptr() : nullptr);
  add("generator", generator.ptr());
  add("image_discriminator", image_discriminator ? image_discriminator.ptr() : nullptr);
  add("occluded_discriminator", occluded_discriminator ? occluded_discriminator.ptr() : nullptr);
  add("clear_discriminator", clear_discriminator ? clear_discriminator.ptr() : nullptr);
  add("place_discriminator", place_discriminator ? place_discriminator.ptr() : nullptr);
  add("place_head", place_head ? place_head.ptr() : nullptr);
  return out;
}

std::vector<torch::Tensor> ProcaNetworks::EncoderGeneratorParameters() const {
  std::vector<torch::Tensor> out;
  const auto add = [&](const std::shared_ptr<torch::nn::Module>& m) {
    if (!m) return;
    for (const torch::Tensor& t : m->parameters()) out.push_back(t);
  };
  add(place.ptr());
  if (occlusion) add(occlusion.ptr());
  if (appearance) add(appearance.ptr());
  add(generator.ptr());
  if (place_head) add(place_head.ptr());
  return out;
}

std::vector<torch::Tensor> ProcaNetworks::ImageDiscriminatorParameters() const {
  std::vector<torch::Tensor> out;
  const auto add = [&](const std::shared_ptr<torch::nn::Module>& m) {
    for (const torch::Tensor& t : m->parameters()) out.push_back(t);
  };
  if (image_discriminator) add(image_discriminator.ptr());
  if (occluded_discriminator) add(occluded_discriminator.ptr());
  if (clear_discriminator) add(clear_discriminator.ptr());
  return out;
}

torch::Tensor ImagesToTensor(const std::vector<const std::uint8_t*>& rgb, int size) {
  std::vector<torch::Tensor> images;
  images.reserve(rgb.size());
  for (const std::uint8_t* p : rgb) {
    images.push_back(torch::from_blob(const_cast<std::uint8_t*>(p), {size, size, 3}, torch::kUInt8)
                         .permute({2, 0, 1})
                         .to(torch::kFloat32));
  }
  return torch::stack(images).div(127.5).sub(1.0);
}

}  // namespace proca::nets
