// One PROCA training iteration — every loss of eq. 11 and eq. 15 — and the
// state a checkpoint holds. Private to learning/ (includes torch); the
// public entry point is proca_training.h.
#pragma once

#include <map>
#include <string>

#include "learning/place_labels.h"
#include "learning/proca_networks.h"
#include "learning/training_data.h"

namespace proca {

// N unpaired pairs (x, y) with their labels.
struct ProcaBatch {
  torch::Tensor x, y;                        // N x 3 x S x S in [-1, 1]
  torch::Tensor x_domain, y_domain;          // N x k one-hot appearance
  torch::Tensor x_appearance, y_appearance;  // N, int64
  torch::Tensor x_occluded, y_occluded;      // N, float 1 = with occlusion
  torch::Tensor x_place_class, y_place_class;  // N, int64: D_p's class
  // The contrastive place term's images (2P x 3 x S x S) and their relation
  // (2P x 2P: +1 same place, -1 another, 0 neither); undefined without labels.
  // place_target: the graded targets (2P x 2P), undefined for a binary rule.
  torch::Tensor places, place_relation, place_target;

  ProcaBatch To(const torch::Device& device) const;
};

// Crops and flips the sampled images and labels them. The place batch is
// cropped from `place_images` (at spec.PlaceLoad()), or from `images` when
// that is null (the place input is the crop size).
ProcaBatch MakeBatch(const ProcaModelSpec& spec, const TrainingSet& set,
                     const std::vector<std::vector<RgbImage>>& images, const std::vector<TrainingPair>& pairs,
                     const PlaceBatch& places = {}, const std::vector<std::vector<RgbImage>>* place_images = nullptr);

// The contrastive place term with target weights (`target`, 2P x 2P: as
// PlaceTarget gives them, or 1 for each positive of a binary rule): per
// image with a same-place partner (relation +1), the cross-entropy of the
// normalised targets against the softmax of its similarities (embedding
// rows are unit vectors) to every labelled image.
torch::Tensor GradedContrastiveLoss(const torch::Tensor& embedding, const torch::Tensor& relation,
                                    const torch::Tensor& target, double temperature);

// What one iteration produced, for the PNG grid (first pair, detached).
struct ProcaTranslations {
  torch::Tensor x, y;
  torch::Tensor y_in_x, x_in_y;    // first translation, x̄ and ȳ
  torch::Tensor x_cycle, y_cycle;  // second translation, x̂ and ŷ
  torch::Tensor x_self, y_self;    // self-reconstruction, x̃ and ỹ
  torch::Tensor x_in_y_rotated;    // x̄' rotated back by f^-1
};

class ProcaTrainer {
 public:
  ProcaTrainer(const ProcaModelSpec& spec, const ProcaLossWeights& weights, const ProcaOptimiser& optimiser,
               const torch::Device& device = torch::kCPU, const ProcaPlaceSupervision& supervision = {});

  // One iteration: the image discriminators, D_p (several steps), then the
  // encoders and the generator. Returns every term (unweighted) by name.
  std::map<std::string, double> Step(const ProcaBatch& batch);

  // Sets every optimiser's rate to its configured value times `scale`.
  void ScaleLearningRates(double scale);

  const ProcaTranslations& LastTranslations() const { return last_; }
  nets::ProcaNetworks& Networks() { return nets_; }
  const ProcaModelSpec& Spec() const { return spec_; }

  void Save(torch::serialize::OutputArchive& archive) const;
  void Load(torch::serialize::InputArchive& archive);

 private:
  struct Forward;
  Forward Run(const ProcaBatch& batch);
  std::map<std::string, torch::Tensor> Losses(const Forward& f);

  ProcaModelSpec spec_;
  ProcaLossWeights weights_;
  ProcaOptimiser optimiser_;
  ProcaPlaceSupervision supervision_;
  torch::Device device_;
  nets::ProcaNetworks nets_;
  std::unique_ptr<torch::optim::Adam> generator_opt_, discriminator_opt_, place_opt_;
  ProcaTranslations last_;
};

}  // namespace proca
