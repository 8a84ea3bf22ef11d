#include "learning/place_encoder.h"

#include "learning/checkpoint_archive.h"
#include "learning/proca_networks.h"
#include "learning/proca_training.h"

namespace proca {

namespace fs = std::filesystem;

struct PlaceEncoder::Impl {
  fs::path checkpoint;
  ProcaModelSpec spec;
  std::unique_ptr<nets::ProcaNetworks> nets;
};

PlaceEncoder::PlaceEncoder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PlaceEncoder::~PlaceEncoder() = default;

std::unique_ptr<PlaceEncoder> PlaceEncoder::Load(const fs::path& run, int threads) {
  at::set_num_threads(std::max(1, threads));
  auto impl = std::make_unique<Impl>();
  impl->checkpoint = fs::is_directory(run) ? ModelCheckpoint(run) : run;
  if (impl->checkpoint.empty()) throw InputError(run.string() + ": no checkpoint in this run (checkpoints/iter-*.pt)");
  torch::serialize::InputArchive archive;
  impl->spec = OpenCheckpoint(impl->checkpoint, &archive).spec;
  impl->nets = std::make_unique<nets::ProcaNetworks>(impl->spec);
  try {
    for (const auto& [name, m] : impl->nets->Named()) {
      if (name != "place_encoder" && name != "occlusion_encoder" && name != "appearance_encoder" &&
          name != "generator" && name != "place_head") {
        continue;
      }
      torch::serialize::InputArchive sub;
      archive.read("net/" + name, sub);
      m->load(sub);
      m->eval();
      CheckFiniteWeights(*m, impl->checkpoint.string() + ": net/" + name);
    }
  } catch (const c10::Error& e) {
    const std::string what = e.what_without_backtrace();
    throw InputError(impl->checkpoint.string() + ": checkpoint cannot be loaded (" +
                     what.substr(0, what.find('\n')) + ")");
  }
  return std::unique_ptr<PlaceEncoder>(new PlaceEncoder(std::move(impl)));
}

const ProcaModelSpec& PlaceEncoder::Spec() const { return impl_->spec; }
const fs::path& PlaceEncoder::Checkpoint() const { return impl_->checkpoint; }
int PlaceEncoder::Channels() const { return impl_->spec.profile.PlaceChannels(); }
int PlaceEncoder::Size() const { return impl_->spec.PlaceCodeSize(); }

RgbImage PlaceEncoder::Prepare(const fs::path& image) const {
  return ReadTrainingImage(image, impl_->spec.profile.crop_size);
}

RgbImage PlaceEncoder::PreparePlace(const fs::path& image) const {
  return ReadTrainingImage(image, impl_->spec.PlaceInput());
}

namespace {

torch::Tensor OneHot(const std::vector<int>& domains, int count) {
  std::vector<int64_t> d(domains.begin(), domains.end());
  for (int64_t v : d) {
    if (v < 0 || v >= count) throw InputError("appearance domain out of range");
  }
  return torch::nn::functional::one_hot(torch::tensor(d, torch::kInt64), count).to(torch::kFloat32);
}

torch::Tensor Batch(const std::vector<RgbImage>& images, int size) {
  std::vector<const std::uint8_t*> rgb;
  for (const RgbImage& im : images) {
    if (im.size != size || im.rgb.size() != static_cast<std::size_t>(size) * size * 3) {
      throw InputError("PlaceEncoder: images must be " + std::to_string(size) + "x" + std::to_string(size) +
                       " RGB (use Prepare)");
    }
    rgb.push_back(im.rgb.data());
  }
  return nets::ImagesToTensor(rgb, size);
}

// The side shared by a batch of square images (the place encoder takes any).
int CommonSize(const std::vector<RgbImage>& images) {
  const int size = images.front().size;
  for (const RgbImage& im : images) {
    if (im.size != size) throw InputError("PlaceEncoder: the images of one batch must have one size");
  }
  return size;
}

std::vector<std::vector<float>> Rows(const torch::Tensor& t) {
  const torch::Tensor flat = t.flatten(1).contiguous().to(torch::kFloat32);
  std::vector<std::vector<float>> out(flat.size(0));
  for (int64_t i = 0; i < flat.size(0); ++i) {
    const float* p = flat[i].data_ptr<float>();
    out[i].assign(p, p + flat.size(1));
  }
  return out;
}

}  // namespace

std::vector<std::vector<float>> PlaceEncoder::Encode(const std::vector<RgbImage>& images) const {
  if (images.empty()) return {};
  torch::NoGradGuard no_grad;
  return Rows(impl_->nets->place->forward(Batch(images, CommonSize(images))));
}

std::vector<std::vector<float>> PlaceEncoder::EncodeHead(const std::vector<RgbImage>& images) const {
  if (!impl_->nets->place_head) {
    throw InputError(impl_->checkpoint.string() + ": this run has no place head (trained without place labels)");
  }
  if (images.empty()) return {};
  torch::NoGradGuard no_grad;
  const torch::Tensor code = impl_->nets->place->forward(Batch(images, CommonSize(images)));
  const torch::Tensor head = impl_->nets->place_head->forward(code).flatten(1);
  return Rows(torch::nn::functional::normalize(head, torch::nn::functional::NormalizeFuncOptions().dim(1)));
}

std::vector<std::vector<float>> PlaceEncoder::EncodeAppearance(const std::vector<RgbImage>& images,
                                                               int domain) const {
  if (!impl_->nets->appearance) return std::vector<std::vector<float>>(images.size());
  if (images.empty()) return {};
  torch::NoGradGuard no_grad;
  const torch::Tensor x = Batch(images, impl_->spec.profile.crop_size);
  const torch::Tensor one_hot = OneHot(std::vector<int>(images.size(), domain), impl_->spec.Appearances());
  return Rows(impl_->nets->appearance->forward(x, one_hot).mean);
}

std::vector<std::vector<float>> PlaceEncoder::EncodeOcclusion(const std::vector<RgbImage>& images) const {
  if (!impl_->nets->occlusion) return std::vector<std::vector<float>>(images.size());
  if (images.empty()) return {};
  torch::NoGradGuard no_grad;
  return Rows(impl_->nets->occlusion->forward(Batch(images, impl_->spec.profile.crop_size)));
}

std::vector<RgbImage> PlaceEncoder::Translate(const std::vector<RgbImage>& scenes,
                                              const std::vector<RgbImage>& styles,
                                              const std::vector<int>& style_domains) const {
  const ProcaModelSpec& spec = impl_->spec;
  if (!spec.parts.translation) {
    throw InputError(impl_->checkpoint.string() + ": variant \"" + spec.variant +
                     "\" does not translate (the default with place labels; train with --variant full to translate)");
  }
  if (scenes.size() != styles.size() || styles.size() != style_domains.size()) {
    throw InputError("PlaceEncoder::Translate: as many styles and domains as scenes");
  }
  if (scenes.empty()) return {};
  torch::NoGradGuard no_grad;
  const int size = spec.profile.crop_size;
  auto& n = *impl_->nets;
  const torch::Tensor style = Batch(styles, size);
  const torch::Tensor one_hot = OneHot(style_domains, spec.Appearances());
  // The conditioning of training: [appearance code; one-hot], or the one-hot
  // alone without an appearance encoder (PROCA-O).
  const torch::Tensor condition =
      n.appearance ? torch::cat({n.appearance->forward(style, one_hot).mean, one_hot}, 1) : one_hot;
  const torch::Tensor occlusion = n.occlusion ? n.occlusion->forward(style) : torch::Tensor();
  const torch::Tensor out = n.generator->forward(n.place->forward(Batch(scenes, size)), occlusion, condition);
  const torch::Tensor bytes =
      out.add(1.0).mul(127.5).round().clamp(0, 255).to(torch::kUInt8).permute({0, 2, 3, 1}).contiguous();
  std::vector<RgbImage> images(scenes.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::uint8_t* p = bytes[static_cast<int64_t>(i)].data_ptr<std::uint8_t>();
    images[i].size = size;
    images[i].rgb.assign(p, p + static_cast<std::size_t>(size) * size * 3);
  }
  return images;
}

}  // namespace proca
