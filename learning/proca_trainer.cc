#include "learning/proca_trainer.h"

#include <algorithm>

#include "learning/checkpoint_archive.h"

namespace proca {

namespace F = torch::nn::functional;
using torch::Tensor;

ProcaBatch ProcaBatch::To(const torch::Device& d) const {
  const auto to = [&](const Tensor& t) { return t.defined() ? t.to(d) : t; };
  return {x.to(d),           y.to(d),           x_domain.to(d),      y_domain.to(d),
          x_appearance.to(d), y_appearance.to(d), x_occluded.to(d),   y_occluded.to(d),
          x_place_class.to(d), y_place_class.to(d), to(places),       to(place_relation),
          to(place_target)};
}

namespace {

// The crop (and flip) of one sampled image, as a 3 x S x S tensor in [-1, 1].
Tensor SampleTensor(int crop_size, const std::vector<std::vector<RgbImage>>& images, const TrainingSample& s) {
  const RgbImage& img = images.at(s.domain).at(s.index);
  Tensor t = nets::ImagesToTensor({img.rgb.data()}, img.size)[0];
  t = t.slice(1, s.crop_y, s.crop_y + crop_size).slice(2, s.crop_x, s.crop_x + crop_size);
  if (s.flip) t = t.flip({2});
  if (s.recolour.on) {
    const RegionRecolour& r = s.recolour;
    const int64_t x = std::min<int64_t>(static_cast<int64_t>(r.seed_x * crop_size), crop_size - 1);
    const int64_t y = std::min<int64_t>(static_cast<int64_t>(r.seed_y * crop_size), crop_size - 1);
    const Tensor seed = t.index({torch::indexing::Slice(), y, x}).view({3, 1, 1});
    const Tensor target = torch::tensor({r.colour[0], r.colour[1], r.colour[2]}, torch::kFloat32).view({3, 1, 1});
    const Tensor weight = (-(t - seed).square().sum(0, true) / (2 * r.width * r.width)).exp();
    t = (t + weight * (target - seed)).clamp(-1, 1);
  }
  return t.contiguous();
}

// Per-sample mean absolute difference.
Tensor L1PerSample(const Tensor& a, const Tensor& b) { return (a - b).abs().flatten(1).mean(1); }

// Mean over the batch of per-sample values weighted by mask (0/1); samples
// masked out count as zero, so the term's scale does not depend on the mix.
Tensor Masked(const Tensor& per_sample, const Tensor& mask) { return (per_sample * mask).mean(); }

Tensor SwapHalves(const Tensor& t) {
  const auto halves = t.chunk(2, 0);
  return torch::cat({halves[1], halves[0]}, 0);
}

// Non-saturating GAN loss on logits, per sample (mean over the patch map).
Tensor GanPerSample(const Tensor& logits, bool real) {
  const Tensor target = real ? torch::ones_like(logits) : torch::zeros_like(logits);
  return F::binary_cross_entropy_with_logits(
             logits, target, F::BinaryCrossEntropyWithLogitsFuncOptions().reduction(torch::kNone))
      .flatten(1)
      .mean(1);
}

Tensor MultiScaleGan(const std::vector<Tensor>& scales, bool real) {
  Tensor sum = GanPerSample(scales[0], real);
  for (std::size_t i = 1; i < scales.size(); ++i) sum = sum + GanPerSample(scales[i], real);
  return sum;
}

torch::optim::AdamOptions Adam(double lr, const ProcaOptimiser& optimiser) {
  return torch::optim::AdamOptions(lr).betas({optimiser.beta1, optimiser.beta2}).weight_decay(optimiser.weight_decay);
}

}  // namespace

// Supervised contrastive loss (Khosla et al.) with weighted partners. With
// every positive at weight 1 (a binary rule) it is Khosla's: pairs that are
// neither are left out of both sides. Graded, the pairs in between
// (relation 0, target > 0) are counted too, so a nearer partner must come
// out more similar than a farther one.
Tensor GradedContrastiveLoss(const Tensor& embedding, const Tensor& relation, const Tensor& target,
                             double temperature) {
  const Tensor logits = embedding.matmul(embedding.t()) / temperature;
  const Tensor counted = (relation != 0).logical_or(target > 0);
  const Tensor masked = logits.masked_fill(counted.logical_not(), -1e9);
  const Tensor log_prob = logits - torch::logsumexp(masked, 1, true);
  const Tensor has = (relation > 0).any(1);
  const Tensor per_image = -(log_prob * target).sum(1) / target.sum(1).clamp_min(1e-12);
  return per_image.masked_select(has).mean();
}

ProcaBatch MakeBatch(const ProcaModelSpec& spec, const TrainingSet& set,
                     const std::vector<std::vector<RgbImage>>& images, const std::vector<TrainingPair>& pairs,
                     const PlaceBatch& places, const std::vector<std::vector<RgbImage>>* place_images) {
  const int k = spec.Appearances();
  std::vector<Tensor> xs, ys;
  std::vector<int64_t> ax, ay, px, py;
  std::vector<float> ox, oy;
  for (const TrainingPair& pair : pairs) {
    xs.push_back(SampleTensor(spec.profile.crop_size, images, pair.x));
    ys.push_back(SampleTensor(spec.profile.crop_size, images, pair.y));
    const ProcaDomain& dx = set.domains.at(pair.x.domain);
    const ProcaDomain& dy = set.domains.at(pair.y.domain);
    ax.push_back(dx.appearance);
    ay.push_back(dy.appearance);
    ox.push_back(dx.occluded ? 1.f : 0.f);
    oy.push_back(dy.occluded ? 1.f : 0.f);
    px.push_back(spec.occlusion_labels ? 2 * dx.appearance + (dx.occluded ? 1 : 0) : dx.appearance);
    py.push_back(spec.occlusion_labels ? 2 * dy.appearance + (dy.occluded ? 1 : 0) : dy.appearance);
  }
  const auto longs = [](const std::vector<int64_t>& v) { return torch::tensor(v, torch::kInt64); };
  const auto floats = [](const std::vector<float>& v) { return torch::tensor(v, torch::kFloat32); };
  ProcaBatch b;
  b.x = torch::stack(xs);
  b.y = torch::stack(ys);
  b.x_appearance = longs(ax);
  b.y_appearance = longs(ay);
  b.x_domain = F::one_hot(b.x_appearance, k).to(torch::kFloat32);
  b.y_domain = F::one_hot(b.y_appearance, k).to(torch::kFloat32);
  b.x_occluded = floats(ox);
  b.y_occluded = floats(oy);
  b.x_place_class = longs(px);
  b.y_place_class = longs(py);
  if (!places.samples.empty()) {
    std::vector<Tensor> ps;
    const auto& source = place_images ? *place_images : images;
    for (const TrainingSample& s : places.samples) ps.push_back(SampleTensor(spec.PlaceInput(), source, s));
    b.places = torch::stack(ps);
    const int64_t n = static_cast<int64_t>(places.samples.size());
    std::vector<float> rel(places.relation.begin(), places.relation.end());
    b.place_relation = torch::tensor(rel, torch::kFloat32).view({n, n});
    if (!places.target.empty()) b.place_target = torch::tensor(places.target, torch::kFloat32).view({n, n});
  }
  return b;
}

// Everything one forward pass computes. Stacked tensors hold x's half first,
// then y's (2N rows); "in domain" rows follow the same order: row i of
// `fake` is in the domain of row i of `images`.
struct ProcaTrainer::Forward {
  Tensor images, domains, appearance_labels, occluded, place_classes;
  Tensor place, occlusion;           // E^p, E^o of the inputs
  nets::AppearanceCode appearance;   // E^a of the inputs
  Tensor appearance_sample;
  Tensor self;                       // x̃, ỹ
  Tensor fake;                       // ȳ (in x's domain), x̄ (in y's domain)
  Tensor fake_place, fake_occlusion; // codes of the translations
  nets::AppearanceCode fake_appearance;
  Tensor cycle;                      // x̂, ŷ
  Tensor prior, prior_image, prior_regressed;  // appearance latent regression
  Tensor rotated, fake_rotated, cycle_rotated; // geometry: f(inputs), ȳ' x̄', x̂' ŷ'
  Tensor place_embedding, place_relation, place_target;  // the contrastive place term
};

ProcaTrainer::ProcaTrainer(const ProcaModelSpec& spec, const ProcaLossWeights& weights,
                           const ProcaOptimiser& optimiser, const torch::Device& device,
                           const ProcaPlaceSupervision& supervision)
    : spec_(spec), weights_(weights), optimiser_(optimiser), supervision_(supervision), device_(device), nets_(spec) {
  for (const auto& [name, m] : nets_.Named()) m->to(device_);
  generator_opt_ = std::make_unique<torch::optim::Adam>(nets_.EncoderGeneratorParameters(),
                                                        Adam(optimiser.lr, optimiser));
  const std::vector<Tensor> d = nets_.ImageDiscriminatorParameters();
  if (!d.empty()) discriminator_opt_ = std::make_unique<torch::optim::Adam>(d, Adam(optimiser.lr, optimiser));
  if (nets_.place_discriminator) {
    place_opt_ = std::make_unique<torch::optim::Adam>(nets_.place_discriminator->parameters(),
                                                      Adam(optimiser.place_discriminator_lr, optimiser));
  }
}

void ProcaTrainer::ScaleLearningRates(double scale) {
  const auto set = [scale](const std::unique_ptr<torch::optim::Adam>& opt, double lr) {
    if (!opt) return;
    for (auto& group : opt->param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr * scale);
  };
  set(generator_opt_, optimiser_.lr);
  set(discriminator_opt_, optimiser_.lr);
  set(place_opt_, optimiser_.place_discriminator_lr);
}

ProcaTrainer::Forward ProcaTrainer::Run(const ProcaBatch& in) {
  const ProcaBatch b = in.To(device_);
  const ProcaParts& parts = spec_.parts;
  auto& n = nets_;
  Forward f;
  f.images = torch::cat({b.x, b.y}, 0);
  f.domains = torch::cat({b.x_domain, b.y_domain}, 0);
  f.appearance_labels = torch::cat({b.x_appearance, b.y_appearance}, 0);
  f.occluded = torch::cat({b.x_occluded, b.y_occluded}, 0);
  f.place_classes = torch::cat({b.x_place_class, b.y_place_class}, 0);

  // The generator's conditioning for codes `a` (may be undefined) in `domains`.
  const auto condition = [&](const Tensor& a, const Tensor& domains) -> Tensor {
    if (parts.appearance) return torch::cat({a, domains}, 1);
    if (parts.translation) return domains;
    return Tensor();
  };
  const auto occlusion_of = [&](const Tensor& images) {
    return parts.occlusion ? n.occlusion->forward(images) : Tensor();
  };

  f.place = n.place->forward(f.images);
  f.occlusion = occlusion_of(f.images);
  if (b.places.defined() && weights_.place_contrastive > 0) {
    Tensor code = n.place->forward(b.places);
    if (n.place_head) code = n.place_head->forward(code);
    f.place_embedding = F::normalize(code.flatten(1), F::NormalizeFuncOptions().dim(1));
    f.place_relation = b.place_relation;
    f.place_target = b.place_target;
  }
  if (parts.appearance) {
    f.appearance = n.appearance->forward(f.images, f.domains);
    f.appearance_sample = f.appearance.Sample();
  }
  f.self = n.generator->forward(f.place, f.occlusion, condition(f.appearance_sample, f.domains));
  if (!parts.translation) return f;

  // First translation (eq. 2): swap the place codes.
  f.fake = n.generator->forward(SwapHalves(f.place), f.occlusion, condition(f.appearance_sample, f.domains));
  f.fake_place = n.place->forward(f.fake);
  f.fake_occlusion = occlusion_of(f.fake);
  Tensor fake_sample;
  if (parts.appearance) {
    f.fake_appearance = n.appearance->forward(f.fake, f.domains);
    fake_sample = f.fake_appearance.Sample();
  }
  // Second translation (eq. 3): swap the translations' place codes back;
  // occlusion and appearance stay with the domain.
  f.cycle = n.generator->forward(SwapHalves(f.fake_place), f.fake_occlusion, condition(fake_sample, f.domains));

  if (parts.appearance) {
    // Appearance latent regression: a code drawn from the prior must come
    // back out of the image it generated (in the other image's domain).
    const Tensor other = SwapHalves(f.domains);
    f.prior = torch::randn_like(f.appearance.mean);
    f.prior_image = n.generator->forward(f.place, f.occlusion, condition(f.prior, other));
    f.prior_regressed = n.appearance->forward(f.prior_image, other).mean;
  }
  if (parts.geometry) {
    // Eq. 8: the same translations from rotated inputs, and their cycle.
    f.rotated = nets::RotateClockwise(f.images);
    f.fake_rotated = n.generator->forward(SwapHalves(n.place->forward(f.rotated)), f.occlusion,
                                          condition(f.appearance_sample, f.domains));
    f.cycle_rotated = n.generator->forward(SwapHalves(n.place->forward(f.fake_rotated)), f.fake_occlusion,
                                           condition(fake_sample, f.domains));
  }
  return f;
}

std::map<std::string, Tensor> ProcaTrainer::Losses(const Forward& f) {
  const ProcaParts& parts = spec_.parts;
  auto& n = nets_;
  const ProcaLossWeights& w = weights_;
  std::map<std::string, Tensor> l;
  l["self_reconstruction"] = L1PerSample(f.self, f.images).mean();
  if (f.place_embedding.defined()) {
    const Tensor target =
        f.place_target.defined() ? f.place_target : (f.place_relation > 0).to(f.place_embedding.dtype());
    l["place_contrastive"] =
        GradedContrastiveLoss(f.place_embedding, f.place_relation, target, supervision_.temperature);
  }
  if (parts.translation) {
    l["cross_cycle"] = L1PerSample(f.cycle, f.images).mean();
    l["place_regression"] = (SwapHalves(f.fake_place) - f.place).abs().mean();
    // E^p fools D_p when D_p cannot tell the domain: cross-entropy to the
    // uniform distribution over D_p's classes.
    l["place_adversarial"] = -torch::log_softmax(n.place_discriminator->forward(f.place), 1).mean();
  }
  if (parts.appearance) {
    const Tensor& mu = f.appearance.mean;
    const Tensor& lv = f.appearance.log_variance;
    l["kl"] = 0.5 * (mu.pow(2) + lv.exp() - 1 - lv).sum(1).mean();
    l["appearance_regression"] = (f.prior_regressed - f.prior).abs().mean();
    const nets::DiscriminatorOutput d = n.image_discriminator->forward(f.fake);
    l["appearance_adversarial"] = GanPerSample(d.real_logits, true).mean();
    l["classification_generator"] = F::cross_entropy(d.class_logits, f.appearance_labels);
  }
  if (parts.occlusion) {
    const Tensor clear = 1 - f.occluded;
    l["occlusion_adversarial"] =
        Masked(MultiScaleGan(n.occluded_discriminator->forward(f.fake), true), f.occluded) +
        Masked(MultiScaleGan(n.clear_discriminator->forward(f.fake), true), clear);
  }
  if (parts.geometry) {
    // Only where the translation's target domain is without occlusion: there
    // the occlusion code carries nothing that the rotation would misplace.
    const Tensor target_clear = 1 - f.occluded;
    const Tensor gc = L1PerSample(f.fake, nets::RotateCounterClockwise(f.fake_rotated)) +
                      L1PerSample(f.fake_rotated, nets::RotateClockwise(f.fake));
    l["geometry"] = Masked(gc, target_clear);
    // The cycle crosses both domains, so both must be without occlusion.
    const auto halves = target_clear.chunk(2, 0);
    const Tensor both = halves[0] * halves[1];
    l["cross_cycle_geometry"] = Masked(L1PerSample(f.cycle_rotated, f.rotated), torch::cat({both, both}, 0));
  }
  std::map<std::string, double> weight;
  for (const auto& [name, value] : w.Named()) weight[name] = value;
  Tensor total = torch::zeros({}, f.images.options());
  for (const auto& [name, value] : l) total = total + weight.at(name) * value;
  l["generator_total"] = total;
  return l;
}

std::map<std::string, double> ProcaTrainer::Step(const ProcaBatch& batch) {
  for (const auto& [name, m] : nets_.Named()) m->train();
  const Forward f = Run(batch);
  std::map<std::string, double> log;
  auto& n = nets_;

  if (discriminator_opt_) {
    discriminator_opt_->zero_grad();
    const Tensor fake = f.fake.detach();
    Tensor total = torch::zeros({}, f.images.options());
    if (n.image_discriminator) {
      const nets::DiscriminatorOutput real = n.image_discriminator->forward(f.images);
      const Tensor d_image = GanPerSample(real.real_logits, true).mean() +
                             GanPerSample(n.image_discriminator->forward(fake).real_logits, false).mean();
      const Tensor d_class = F::cross_entropy(real.class_logits, f.appearance_labels);
      total = total + weights_.appearance_adversarial * d_image + weights_.classification_discriminator * d_class;
      log["discriminator_image"] = d_image.item<double>();
      log["classification_discriminator"] = d_class.item<double>();
    }
    if (n.occluded_discriminator) {
      const Tensor clear = 1 - f.occluded;
      const Tensor d_occ =
          Masked(MultiScaleGan(n.occluded_discriminator->forward(f.images), true), f.occluded) +
          Masked(MultiScaleGan(n.occluded_discriminator->forward(fake), false), f.occluded) +
          Masked(MultiScaleGan(n.clear_discriminator->forward(f.images), true), clear) +
          Masked(MultiScaleGan(n.clear_discriminator->forward(fake), false), clear);
      total = total + weights_.occlusion_adversarial * d_occ;
      log["discriminator_occlusion"] = d_occ.item<double>();
    }
    total.backward();
    discriminator_opt_->step();
  }
  if (place_opt_) {
    const Tensor place = f.place.detach();
    for (int s = 0; s < optimiser_.place_discriminator_steps; ++s) {
      place_opt_->zero_grad();
      const Tensor d_place = F::cross_entropy(n.place_discriminator->forward(place), f.place_classes);
      (weights_.place_adversarial * d_place).backward();
      place_opt_->step();
      log["discriminator_place"] = d_place.item<double>();
    }
  }

  generator_opt_->zero_grad();
  const std::map<std::string, Tensor> g = Losses(f);
  g.at("generator_total").backward();
  generator_opt_->step();
  for (const auto& [name, value] : g) log[name] = value.item<double>();

  torch::NoGradGuard no_grad;
  const int64_t half = f.images.size(0) / 2;
  last_.x = f.images[0].detach().cpu();
  last_.y = f.images[half].detach().cpu();
  last_.x_self = f.self[0].detach().cpu();
  last_.y_self = f.self[half].detach().cpu();
  if (f.fake.defined()) {
    last_.y_in_x = f.fake[0].detach().cpu();
    last_.x_in_y = f.fake[half].detach().cpu();
    last_.x_cycle = f.cycle[0].detach().cpu();
    last_.y_cycle = f.cycle[half].detach().cpu();
  }
  if (f.fake_rotated.defined()) {
    last_.x_in_y_rotated = nets::RotateCounterClockwise(f.fake_rotated.detach())[half].cpu();
  }
  return log;
}

void ProcaTrainer::Save(torch::serialize::OutputArchive& archive) const {
  for (const auto& [name, m] : nets_.Named()) {
    torch::serialize::OutputArchive sub;
    m->save(sub);
    archive.write("net/" + name, sub);
  }
  const auto save_opt = [&](const char* name, const std::unique_ptr<torch::optim::Adam>& opt) {
    if (!opt) return;
    torch::serialize::OutputArchive sub;
    opt->save(sub);
    archive.write(std::string("opt/") + name, sub);
  };
  save_opt("generator", generator_opt_);
  save_opt("discriminator", discriminator_opt_);
  save_opt("place_discriminator", place_opt_);
}

void ProcaTrainer::Load(torch::serialize::InputArchive& archive) {
  for (const auto& [name, m] : nets_.Named()) {
    torch::serialize::InputArchive sub;
    archive.read("net/" + name, sub);
    m->load(sub);
    CheckFiniteWeights(*m, "net/" + name);
    m->to(device_);
  }
  const auto load_opt = [&](const char* name, const std::unique_ptr<torch::optim::Adam>& opt) {
    if (!opt) return;
    torch::serialize::InputArchive sub;
    archive.read(std::string("opt/") + name, sub);
    opt->load(sub);
  };
  load_opt("generator", generator_opt_);
  load_opt("discriminator", discriminator_opt_);
  load_opt("place_discriminator", place_opt_);
}

}  // namespace proca
