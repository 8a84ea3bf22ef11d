#include "learning/proca_networks.h"

#include <gtest/gtest.h>

namespace proca::nets {
namespace {

using Shape = std::vector<int64_t>;

ProcaModelSpec SpecOf(const std::string& profile, int crop) {
  ProcaModelSpec spec;
  spec.profile = ProcaProfileByName(profile);
  spec.profile.crop_size = crop;
  spec.appearances = {"A", "B", "C", "D", "E", "F", "G", "H", "I", "J", "K", "L"};
  return spec;
}

Shape ShapeOf(const torch::Tensor& t) { return t.sizes().vec(); }

void ExpectModuleShapes(const std::string& profile, int crop) {
  SCOPED_TRACE(profile);
  torch::NoGradGuard no_grad;
  const ProcaModelSpec spec = SpecOf(profile, crop);
  const ProcaProfile& p = spec.profile;
  ProcaNetworks n(spec);
  const int64_t c = p.PlaceChannels(), s = crop / 4;
  const torch::Tensor x = torch::rand({2, 3, crop, crop}) * 2 - 1;
  const torch::Tensor one_hot = torch::nn::functional::one_hot(torch::tensor({0, 5}), 12).to(torch::kFloat32);

  const torch::Tensor place = n.place->forward(x), occ = n.occlusion->forward(x);
  EXPECT_EQ(ShapeOf(place), (Shape{2, c, s, s}));
  EXPECT_EQ(ShapeOf(occ), (Shape{2, c, s, s}));
  const AppearanceCode a = n.appearance->forward(x, one_hot);
  EXPECT_EQ(ShapeOf(a.mean), (Shape{2, p.appearance_dim}));
  EXPECT_EQ(ShapeOf(a.log_variance), (Shape{2, p.appearance_dim}));
  const torch::Tensor image = n.generator->forward(place, occ, torch::cat({a.mean, one_hot}, 1));
  EXPECT_EQ(ShapeOf(image), (Shape{2, 3, crop, crop}));
  EXPECT_LE(image.abs().max().item<float>(), 1.f);  // tanh

  const DiscriminatorOutput d = n.image_discriminator->forward(x);
  const int64_t patch = crop >> p.discriminator_layers;
  EXPECT_EQ(ShapeOf(d.real_logits), (Shape{2, 1, patch, patch}));
  EXPECT_EQ(ShapeOf(d.class_logits), (Shape{2, 12}));
  const std::vector<torch::Tensor> scales = n.occluded_discriminator->forward(x);
  ASSERT_EQ(static_cast<int>(scales.size()), p.discriminator_scales);
  EXPECT_EQ(scales[0].size(1), 1);
  EXPECT_LT(scales.back().size(2), scales[0].size(2));
  EXPECT_EQ(ShapeOf(n.place_discriminator->forward(place)), (Shape{2, 24}));  // appearance x occlusion
}

TEST(ProcaNetworksTest, ModuleShapesCpuProfile) { ExpectModuleShapes("cpu", 64); }

// The paper's channels on a smaller input (the 216 px generator costs tens
// of GMAC), then the place code at the paper's size.
TEST(ProcaNetworksTest, ModuleShapesPaperProfile) {
  ExpectModuleShapes("paper", 128);
  torch::NoGradGuard no_grad;
  ProcaModelSpec spec = SpecOf("paper", 216);
  spec.parts = ProcaPartsOfVariant("all");
  ProcaNetworks n(spec);
  EXPECT_EQ(ShapeOf(n.place->forward(torch::zeros({1, 3, 216, 216}))), (Shape{1, 256, 54, 54}));
}

TEST(ProcaNetworksTest, VariantsBuildOnlyTheirParts) {
  ProcaModelSpec spec = SpecOf("cpu", 64);
  spec.parts = ProcaPartsOfVariant("A");
  ProcaNetworks a(spec);
  EXPECT_FALSE(a.occlusion);
  EXPECT_FALSE(a.occluded_discriminator);
  EXPECT_TRUE(a.appearance);
  spec.parts = ProcaPartsOfVariant("O");
  ProcaNetworks o(spec);
  EXPECT_FALSE(o.appearance);
  EXPECT_FALSE(o.image_discriminator);
  EXPECT_TRUE(o.occlusion);
  spec.parts = ProcaPartsOfVariant("all");
  ProcaNetworks all(spec);
  EXPECT_EQ(all.Named().size(), 2u);  // place encoder and generator
}

TEST(ProcaNetworksTest, RotationIsClockwiseAndInverted) {
  // A 2x2 image [[1, 2], [3, 4]] turned clockwise is [[3, 1], [4, 2]].
  const torch::Tensor img = torch::tensor({1.f, 2.f, 3.f, 4.f}).view({1, 1, 2, 2});
  const torch::Tensor cw = RotateClockwise(img);
  EXPECT_TRUE(torch::equal(cw, torch::tensor({3.f, 1.f, 4.f, 2.f}).view({1, 1, 2, 2})));
  EXPECT_TRUE(torch::equal(RotateCounterClockwise(cw), img));
}

}  // namespace
}  // namespace proca::nets
