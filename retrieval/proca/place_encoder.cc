#include "retrieval/proca/place_encoder.h"

#include "retrieval/proca/checkpoint_archive.h"
#include "retrieval/proca/proca_networks.h"
#include "retrieval/proca/proca_training.h"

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
  impl->checkpoint = fs::is_directory(run) ? LatestCheckpoint(run) : run;
  if (impl->checkpoint.empty()) throw InputError(run.string() + ": no checkpoint in this run (checkpoints/iter-*.pt)");
  torch::serialize::InputArchive archive;
  impl->spec = OpenCheckpoint(impl->checkpoint, &archive).spec;
  impl->nets = std::make_unique<nets::ProcaNetworks>(impl->spec);
  try {
    for (const auto& [name, m] : impl->nets->Named()) {
      if (name != "place_encoder" && name != "occlusion_encoder" && name != "appearance_encoder") continue;
      torch::serialize::InputArchive sub;
      archive.read("net/" + name, sub);
      m->load(sub);
      m->eval();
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
int PlaceEncoder::Size() const { return impl_->spec.profile.PlaceSize(); }

RgbImage PlaceEncoder::Prepare(const fs::path& image) const {
  return ReadTrainingImage(image, impl_->spec.profile.crop_size);
}

namespace {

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
  return Rows(impl_->nets->place->forward(Batch(images, impl_->spec.profile.crop_size)));
}

std::vector<std::vector<float>> PlaceEncoder::EncodeAppearance(const std::vector<RgbImage>& images,
                                                               int domain) const {
  if (!impl_->nets->appearance) return std::vector<std::vector<float>>(images.size());
  if (images.empty()) return {};
  if (domain < 0 || domain >= impl_->spec.Appearances()) throw InputError("appearance domain out of range");
  torch::NoGradGuard no_grad;
  const torch::Tensor x = Batch(images, impl_->spec.profile.crop_size);
  const torch::Tensor one_hot =
      torch::nn::functional::one_hot(torch::full({x.size(0)}, domain, torch::kInt64), impl_->spec.Appearances())
          .to(torch::kFloat32);
  return Rows(impl_->nets->appearance->forward(x, one_hot).mean);
}

std::vector<std::vector<float>> PlaceEncoder::EncodeOcclusion(const std::vector<RgbImage>& images) const {
  if (!impl_->nets->occlusion) return std::vector<std::vector<float>>(images.size());
  if (images.empty()) return {};
  torch::NoGradGuard no_grad;
  return Rows(impl_->nets->occlusion->forward(Batch(images, impl_->spec.profile.crop_size)));
}

}  // namespace proca
