// The PROCA place code as a retrieval descriptor. `full` is the paper's
// test-time descriptor: the flattened place code (256 x 54 x 54 floats at
// the paper profile), L2-normalised. `compact` average-pools the code on a
// grid x grid layout (default: the cells of the code at the run's place
// input), L2-normalises, projects onto the references' principal
// directions — `span`: uncentred and unwhitened, which ranks exactly as the
// pooled code does in as many floats as references; `whiten`: centred
// PCA-whitening — and L2-normalises again; for a run with a learned place
// head it is the head's output as trained (no PCA). Images are resized to
// an `input` x `input` square first (ProcaCodeOptions::input, by
// default DefaultPlaceTestInput of the run), recorded with the index.
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/input_error.h"
#include "core/json_fields.h"
#include "core/text_io.h"
#include "learning/place_encoder.h"
#include "retrieval/descriptor_methods.h"
#include "retrieval/float_matrix_io.h"
#include "retrieval/pca_whitening.h"

namespace proca {
namespace {

namespace fs = std::filesystem;

void Normalise(std::vector<float>* v) {
  double s = 0;
  for (float x : *v) s += static_cast<double>(x) * x;
  const float inv = s > 0 ? static_cast<float>(1.0 / std::sqrt(s)) : 0.f;
  for (float& x : *v) x *= inv;
}

// Mean of each channel over each of grid x grid cells: C * grid^2 floats.
std::vector<float> GridPool(const std::vector<float>& code, int channels, int size, int grid) {
  std::vector<float> out;
  out.reserve(static_cast<std::size_t>(channels) * grid * grid);
  for (int gy = 0; gy < grid; ++gy) {
    const int y0 = gy * size / grid, y1 = (gy + 1) * size / grid;
    for (int gx = 0; gx < grid; ++gx) {
      const int x0 = gx * size / grid, x1 = (gx + 1) * size / grid;
      for (int c = 0; c < channels; ++c) {
        double s = 0;
        for (int y = y0; y < y1; ++y) {
          for (int x = x0; x < x1; ++x) s += code[(static_cast<std::size_t>(c) * size + y) * size + x];
        }
        out.push_back(static_cast<float>(s / std::max(1, (y1 - y0) * (x1 - x0))));
      }
    }
  }
  return out;
}

class ProcaDescriptor : public GlobalDescriptor {
 public:
  ProcaDescriptor(const DescriptorOptions& o, std::shared_ptr<PlaceEncoder> encoder, int input)
      : o_(o), encoder_(std::move(encoder)), input_(input) {}

  std::string Method() const override { return "proca"; }
  int Dimension() const override {
    const int cells = Cells() * Cells();
    if (o_.proca.descriptor == "full") return encoder_->Channels() * cells;
    if (UsesHead()) return encoder_->Spec().place_head_channels * cells;
    return pca_.OutputDimension();
  }
  // compact from a run with a learned place head: its output, as trained
  // (no PCA learned on the references).
  bool UsesHead() const { return o_.proca.descriptor == "compact" && encoder_->Spec().place_head_channels > 0; }
  bool UsesPca() const { return o_.proca.descriptor != "full" && !UsesHead(); }
  // Pooling cells per side; 0 asks for the trained code's (so a code
  // computed at three times the place input is average-pooled over 3 x 3
  // cells: as many floats as at the place input, and measured no worse than
  // unpooled).
  int Grid() const { return o_.proca.grid > 0 ? o_.proca.grid : std::min(encoder_->Size(), Cells()); }
  // Cells per side of the place code of an input_ x input_ image.
  int Cells() const { return input_ / 4; }
  RgbImage Prepare(const fs::path& image) const { return ReadTrainingImage(image, input_); }

  // Before PCA: the head's output, the normalised full code or the
  // normalised pooled code.
  std::vector<std::vector<float>> Raw(const std::vector<RgbImage>& images) const {
    if (UsesHead()) return encoder_->EncodeHead(images);
    std::vector<std::vector<float>> codes = encoder_->Encode(images);
    for (std::vector<float>& c : codes) {
      if (o_.proca.descriptor == "compact" && Grid() != Cells()) c = GridPool(c, encoder_->Channels(), Cells(), Grid());
      Normalise(&c);
    }
    return codes;
  }
  std::vector<float> Finish(std::vector<float> raw) const {
    return UsesPca() ? pca_.Apply(raw) : raw;
  }

  std::vector<float> Encode(const GrayImage& image) const override {
    // The network sees colour; a grey image is given as three equal channels.
    std::vector<std::uint8_t> rgb;
    rgb.reserve(image.pixels.size() * 3);
    for (std::uint8_t v : image.pixels) rgb.insert(rgb.end(), {v, v, v});
    const RgbImage square = ResizeRgb(rgb.data(), image.width, image.height, input_);
    return Finish(Raw({square}).front());
  }
  std::vector<float> Encode(const fs::path& image) const override {
    return Finish(Raw({Prepare(image)}).front());
  }

  void Save(const fs::path& dir) const override {
    fs::create_directories(dir);
    const fs::path ckpt = fs::absolute(encoder_->Checkpoint());
    nlohmann::json j = {{"method", "proca"},
                        {"descriptor", o_.proca.descriptor},
                        {"grid", o_.proca.grid},
                        {"input", input_},
                        {"pca_dimension", UsesPca() ? pca_.OutputDimension() : 0},
                        {"place_head", UsesHead()},
                        {"projection", o_.proca.projection},
                        {"whitening_shrinkage", o_.whitening_shrinkage},
                        {"checkpoint", ckpt.string()},
                        {"checkpoint_fingerprint", std::to_string(FileFingerprint(ckpt))},
                        {"variant", encoder_->Spec().variant},
                        {"profile", encoder_->Spec().profile.name}};
    if (UsesPca()) {
      FloatMatrix mean{1, pca_.mean.size(), pca_.mean};
      WriteFloatMatrix(dir / "pca-mean.f32", mean);
      WriteFloatMatrix(dir / "pca-projection.f32", pca_.projection);
    }
    WriteFileAtomically(dir / "descriptor.json", j.dump(2) + "\n");
  }

  DescriptorOptions o_;
  std::shared_ptr<PlaceEncoder> encoder_;
  int input_;
  PcaWhitening pca_;
};

void CheckProcaOptions(const DescriptorOptions& options) {
  if (options.proca.descriptor != "full" && options.proca.descriptor != "compact") {
    throw InputError("--descriptor must be full or compact, got '" + options.proca.descriptor + "'");
  }
  if (options.proca.grid < 0) throw InputError("--proca-grid must be 0 (no pooling) or at least 1");
  if (options.proca.projection != "span" && options.proca.projection != "whiten") {
    throw InputError("--proca-projection must be span or whiten, got '" + options.proca.projection + "'");
  }
}

// The ranges of the proca options (CheckProcaOptions checks their words).
void CheckProcaRanges(const DescriptorOptions& options, const OptionChecker& checker) {
  checker.Within("--proca-grid", options.proca.grid, 0, 1024);
  if (options.proca.input != 0) {
    checker.Within("--proca-input", options.proca.input, 16, 4096);
    if (options.proca.input % 4 != 0) {
      checker.Fail("--proca-input " + std::to_string(options.proca.input) + " is not a multiple of 4");
    }
  }
  checker.Within("--pca-dimension", options.pca_dimension, 1, 1 << 20);
}

// PROCA place codes from a trained run (options.proca.model).
std::unique_ptr<GlobalDescriptor> TrainProcaDescriptor(const DescriptorOptions& options,
                                                       const std::vector<fs::path>& refs,
                                                       std::vector<std::vector<float>>* out,
                                                       const EncodeProgress& progress) {
  CheckProcaOptions(options);
  if (options.proca.model.empty()) throw InputError("--retrieval proca needs --model RUN (a folder from proca train)");
  std::shared_ptr<PlaceEncoder> encoder(PlaceEncoder::Load(options.proca.model, options.threads));
  const int input = options.proca.input > 0 ? options.proca.input : DefaultPlaceTestInput(encoder->Spec());
  auto d = std::make_unique<ProcaDescriptor>(options, std::move(encoder), input);
  if (options.proca.grid > d->Cells()) {
    throw InputError("--proca-grid " + std::to_string(options.proca.grid) + " exceeds the place code's " +
                     std::to_string(d->Cells()) + " cells per side (at --proca-input " + std::to_string(input) + ")");
  }
  // Batches of images through the network (torch parallelises inside).
  constexpr std::size_t kBatch = 1;
  std::vector<std::vector<float>> raw;
  for (std::size_t i = 0; i < refs.size(); i += kBatch) {
    std::vector<RgbImage> batch;
    for (std::size_t k = i; k < std::min(refs.size(), i + kBatch); ++k) {
      batch.push_back(d->Prepare(refs[k]));
    }
    for (std::vector<float>& r : d->Raw(batch)) raw.push_back(std::move(r));
    if (progress) progress(raw.size(), refs.size());
  }
  if (d->UsesPca()) {
    const bool whiten = options.proca.projection == "whiten";
    d->pca_ = PcaWhitening::Learn(raw, options.pca_dimension, options.whitening_shrinkage, whiten, whiten);
  }
  out->clear();
  for (std::vector<float>& r : raw) out->push_back(d->Finish(std::move(r)));
  return d;
}

// From a descriptor folder whose descriptor.json is `j`.
std::unique_ptr<GlobalDescriptor> LoadProcaDescriptor(const fs::path& dir, const nlohmann::json& j) {
  DescriptorOptions o;
  o.method = "proca";
  o.proca.descriptor = j.at("descriptor").get<std::string>();
  o.proca.grid = JsonInt(j.at("grid"));
  o.whitening_shrinkage = j.at("whitening_shrinkage").get<double>();
  o.proca.projection = j.value("projection", "whiten");  // indexes from before the option whitened
  o.proca.model = j.at("checkpoint").get<std::string>();
  CheckProcaOptions(o);
  const fs::path file = dir / "descriptor.json";
  if (!fs::is_regular_file(o.proca.model)) {
    throw InputError::InFile(file.string(), "the PROCA checkpoint it was built with is gone: " + o.proca.model.string());
  }
  if (std::to_string(FileFingerprint(o.proca.model)) != j.at("checkpoint_fingerprint").get<std::string>()) {
    throw InputError::InFile(file.string(), "built with another model: " + o.proca.model.string() +
                                                " has changed since; rebuild the index");
  }
  std::shared_ptr<PlaceEncoder> encoder(PlaceEncoder::Load(o.proca.model));
  // Indexes from before the option coded at the run's place input.
  o.proca.input = j.value("input", encoder->Spec().PlaceInput());
  if (o.proca.input == 0) throw InputError::InFile(file.string(), "input 0 is not a place input size");
  CheckDescriptorOptions(o, file.string());
  auto d = std::make_unique<ProcaDescriptor>(o, std::move(encoder), o.proca.input);
  if (j.value("place_head", false) != d->UsesHead()) {
    throw InputError::InFile(file.string(), "was built with another kind of compact descriptor; rebuild the index");
  }
  if (d->UsesPca()) {
    d->pca_.mean = ReadFloatMatrix(dir / "pca-mean.f32").data;
    d->pca_.projection = ReadFloatMatrix(dir / "pca-projection.f32");
    const std::size_t pooled = static_cast<std::size_t>(d->encoder_->Channels()) * d->Grid() * d->Grid();
    if (d->pca_.projection.cols != pooled || d->pca_.mean.size() != pooled) {
      throw InputError::InFile(dir.string(), "PCA parameters do not fit the model's pooled code");
    }
  }
  return d;
}

}  // namespace

const DescriptorMethod kProcaMethod = {"proca", CheckProcaRanges, TrainProcaDescriptor, LoadProcaDescriptor};

}  // namespace proca
