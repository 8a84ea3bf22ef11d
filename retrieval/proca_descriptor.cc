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
// With several snapshots (checkpoints of one run) or an ensemble (other
// runs of the same model) the descriptor is their normalised codes side by
// side, scaled so that the whole is a unit vector: the cosine of two images
// is then the mean of the members' cosines.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "core/enum_names.h"
#include "core/input_error.h"
#include "core/json_fields.h"
#include "core/text_io.h"
#include "learning/place_encoder.h"
#include "learning/proca_training.h"
#include "retrieval/descriptor_methods.h"
#include "retrieval/float_matrix_io.h"
#include "retrieval/pca_whitening.h"
#include "retrieval/rerank_map_store.h"
#include "retrieval/view_shift.h"

namespace proca {
namespace {

namespace fs = std::filesystem;

constexpr char kRerankMapFile[] = "rerank-maps.f16";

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

// `model` (a run folder: its newest checkpoint) and the snapshots - 1
// checkpoints of the same run before it, newest first.
std::vector<fs::path> SnapshotCheckpoints(const fs::path& model, int snapshots) {
  if (snapshots < 1) throw InputError("--proca-snapshots must be at least 1, got " + std::to_string(snapshots));
  if (snapshots == 1) return {model};
  const bool folder = fs::is_directory(model);
  const fs::path run = folder ? model : model.parent_path().parent_path();
  std::vector<fs::path> all = Checkpoints(run);
  if (!folder) {
    const auto last = std::find(all.begin(), all.end(), model);
    if (last == all.end()) {
      throw InputError(model.string() + ": --proca-snapshots needs a run folder or a checkpoint in its checkpoints/");
    }
    all.erase(last + 1, all.end());
  }
  if (static_cast<int>(all.size()) < snapshots) {
    throw InputError(run.string() + ": --proca-snapshots " + std::to_string(snapshots) + " needs that many checkpoints, " +
                     "the run has " + std::to_string(all.size()) + (folder ? "" : " up to " + model.filename().string()) +
                     " (proca train --keep-checkpoints)");
  }
  return std::vector<fs::path>(all.rbegin(), all.rbegin() + snapshots);
}

}  // namespace

namespace {

constexpr std::pair<ProcaCode, const char*> kProcaCodeNames[] = {{ProcaCode::kFull, "full"},
                                                                  {ProcaCode::kCompact, "compact"}};
constexpr std::pair<CodeProjection, const char*> kProjectionNames[] = {{CodeProjection::kSpan, "span"},
                                                                       {CodeProjection::kWhiten, "whiten"}};

}  // namespace

std::string_view NameOf(ProcaCode code) { return NameIn(kProcaCodeNames, code); }
std::string_view NameOf(CodeProjection projection) { return NameIn(kProjectionNames, projection); }
std::vector<std::string> ProcaCodeNames() { return NamesIn(kProcaCodeNames); }
std::vector<std::string> CodeProjectionNames() { return NamesIn(kProjectionNames); }

ProcaCode ProcaCodeNamed(const std::string& name) {
  if (const std::optional<ProcaCode> c = ValueNamed(kProcaCodeNames, name)) return *c;
  throw InputError("--descriptor must be full or compact, got '" + name + "'");
}

CodeProjection CodeProjectionNamed(const std::string& name) {
  if (const std::optional<CodeProjection> p = ValueNamed(kProjectionNames, name)) return *p;
  throw InputError("--proca-projection must be span or whiten, got '" + name + "'");
}

namespace {

class ProcaDescriptor : public GlobalDescriptor {
 public:
  ProcaDescriptor(const DescriptorOptions& options, std::vector<std::shared_ptr<PlaceEncoder>> encoders, int input)
      : options_(options),
        encoders_(std::move(encoders)),
        encoder_(encoders_.front()),
        input_(input),
        rerank_members_(static_cast<int>(encoders_.size())) {
    if (encoders_.size() > 1 && UsesHead()) {
      throw InputError(
          "--proca-snapshots, --proca-ensemble: a run with a place head codes with the head of one checkpoint only");
    }
  }
  ~ProcaDescriptor() override {
    maps_.reset();
    std::error_code ec;
    if (!owned_maps_file_.empty()) fs::remove(owned_maps_file_, ec);
  }

  std::string Method() const override { return "proca"; }
  int Dimension() const override {
    const int cells = Cells() * Cells();
    if (options_.proca.descriptor == ProcaCode::kFull) return Snapshots() * encoder_->Channels() * cells;
    if (UsesHead()) return encoder_->Spec().place_head_channels * cells;
    return pca_.OutputDimension();
  }
  // compact from a run with a learned place head: its output, as trained
  // (no PCA learned on the references).
  bool UsesHead() const { return options_.proca.descriptor == ProcaCode::kCompact && encoder_->Spec().place_head_channels > 0; }
  bool UsesPca() const { return options_.proca.descriptor != ProcaCode::kFull && !UsesHead(); }
  // Pooling cells per side; 0 asks for the trained code's (so a code
  // computed at three times the place input is average-pooled over 3 x 3
  // cells: as many floats as at the place input, and measured no worse than
  // unpooled).
  int Grid() const { return options_.proca.grid > 0 ? options_.proca.grid : std::min(encoder_->Size(), Cells()); }
  // Cells per side of the place code of an input_ x input_ image.
  int Cells() const { return input_ / 4; }
  int Snapshots() const { return static_cast<int>(encoders_.size()); }
  RgbImage Prepare(const fs::path& image) const { return ReadTrainingImage(image, input_); }

  // Before PCA: the head's output, the normalised full code or the
  // normalised pooled code. `columns`, when given, receives each image's
  // re-ranking columns (AddShiftColumns: its members' place maps).
  std::vector<std::vector<float>> Raw(const std::vector<RgbImage>& images,
                                      std::vector<std::vector<float>>* columns = nullptr) const {
    if (columns) columns->assign(images.size(), {});
    if (UsesHead()) {
      if (columns) {
        const std::vector<std::vector<float>> maps = encoder_->Encode(images);
        for (std::size_t i = 0; i < maps.size(); ++i) AddShiftColumns(maps[i], 0, &(*columns)[i]);
      }
      return encoder_->EncodeHead(images);
    }
    std::vector<std::vector<float>> out(images.size());
    const float share = static_cast<float>(1.0 / std::sqrt(static_cast<double>(Snapshots())));
    for (std::size_t m = 0; m < encoders_.size(); ++m) {
      const std::shared_ptr<PlaceEncoder>& encoder = encoders_[m];
      std::vector<std::vector<float>> codes = encoder->Encode(images);
      if (columns && static_cast<int>(m) < rerank_members_) {
        for (std::size_t i = 0; i < codes.size(); ++i) AddShiftColumns(codes[i], m, &(*columns)[i]);
      }
      for (std::size_t i = 0; i < codes.size(); ++i) {
        std::vector<float>& c = codes[i];
        if (options_.proca.descriptor == ProcaCode::kCompact && Grid() != Cells()) c = GridPool(c, encoder->Channels(), Cells(), Grid());
        Normalise(&c);
        for (float& x : c) x *= share;
        out[i].insert(out[i].end(), c.begin(), c.end());
      }
    }
    return out;
  }
  std::vector<float> Finish(std::vector<float> raw) const {
    return UsesPca() ? pca_.Apply(raw) : raw;
  }

  std::vector<float> Encode(const GrayImage& image) const override {
    // The network sees colour; a grey image is given as three equal channels.
    std::vector<std::uint8_t> rgb;
    rgb.reserve(image.pixels.size() * 3);
    for (std::uint8_t v : image.pixels) rgb.insert(rgb.end(), {v, v, v});
    return EncodeSquare(ResizeRgb(rgb.data(), image.width, image.height, input_), nullptr);
  }
  // Once re-ranking has asked for a query's columns, every query encoded
  // keeps its own for the ViewShifts that follows (one encoding, not two).
  std::vector<float> Encode(const fs::path& image) const override {
    if (!shifts_asked_) return EncodeSquare(Prepare(image), nullptr);
    std::vector<float> columns;
    std::vector<float> code = EncodeSquare(Prepare(image), &columns);
    std::lock_guard<std::mutex> lock(columns_mutex_);
    recent_queries_.emplace_back(image, std::move(columns));
    constexpr std::size_t kRecentQueries = 8;  // a query per thread, and some
    if (recent_queries_.size() > kRecentQueries) recent_queries_.pop_front();
    return code;
  }

  std::vector<float> Encode(const ColorImage& image, std::vector<float>* shift_columns) const override {
    CheckColorImage(image, "image");
    return EncodeSquare(ResizeRgb(image.rgb.data(), image.width, image.height, input_), shift_columns);
  }
  // One square image's code, and its re-ranking columns when asked for.
  std::vector<float> EncodeSquare(const RgbImage& square, std::vector<float>* shift_columns) const {
    if (shift_columns == nullptr) return Finish(Raw({square}).front());
    std::vector<std::vector<float>> columns;
    std::vector<float> raw = std::move(Raw({square}, &columns).front());
    *shift_columns = std::move(columns.front());
    return Finish(std::move(raw));
  }

  // An image's re-ranking columns: each of the first rerank_members_
  // members' place maps as columns of kShiftBands bands (BandColumns), a
  // column of the whole being the members' columns one after another, each
  // scaled by 1/sqrt(members), so that the cosine of two columns is the mean
  // of the members' cosines, as for the global code. A shift is searched up
  // to a third of the width either way (a metre along a street moves a
  // side-looking view by a few percent of it).
  static constexpr int kShiftBands = 8;
  std::size_t MemberColumnDepth() const { return static_cast<std::size_t>(encoder_->Channels()) * kShiftBands; }
  std::size_t ShiftColumnFloats() const { return MemberColumnDepth() * rerank_members_ * Cells(); }
  // Member `member`'s map into its places in `columns` (sized when empty).
  void AddShiftColumns(const std::vector<float>& map, std::size_t member, std::vector<float>* columns) const {
    const std::vector<float> own = BandColumns(map, encoder_->Channels(), Cells(), kShiftBands);
    const std::size_t depth = MemberColumnDepth();
    if (columns->empty()) columns->assign(ShiftColumnFloats(), 0.f);
    const float share = static_cast<float>(1.0 / std::sqrt(static_cast<double>(rerank_members_)));
    for (int x = 0; x < Cells(); ++x) {
      float* to = columns->data() + (x * rerank_members_ + member) * depth;
      const float* from = own.data() + x * depth;
      for (std::size_t k = 0; k < depth; ++k) to[k] = from[k] * share;
    }
  }
  std::vector<float> ImageColumns(const RgbImage& image) const {
    std::vector<float> columns;
    for (int m = 0; m < rerank_members_; ++m) AddShiftColumns(encoders_[m]->Encode({image}).front(), m, &columns);
    return columns;
  }
  bool MeasuresViewShift() const override { return true; }
  bool KeepsRerankMaps() const override { return maps_ != nullptr; }
  std::vector<ViewShift> ViewShifts(const fs::path& query, const std::vector<ShiftCandidate>& candidates) const override {
    shifts_asked_ = true;
    return ViewShifts(QueryColumns(query), candidates);
  }
  std::vector<ViewShift> ViewShifts(const std::vector<float>& query_columns,
                                    const std::vector<ShiftCandidate>& candidates) const override {
    if (query_columns.size() != ShiftColumnFloats()) {
      throw InputError("re-ranking: the query's map has " + std::to_string(query_columns.size()) + " floats, not " +
                       std::to_string(ShiftColumnFloats()) + " (not this index's Encode)");
    }
    std::vector<ViewShift> out;
    for (const ShiftCandidate& c : candidates) {
      out.push_back(MatchViewShift(query_columns, CandidateColumns(c), Cells(), Cells() / 3));
    }
    return out;
  }
  std::vector<float> QueryColumns(const fs::path& image) const {
    {
      std::lock_guard<std::mutex> lock(columns_mutex_);
      for (auto it = recent_queries_.rbegin(); it != recent_queries_.rend(); ++it) {
        if (it->first == image) return it->second;
      }
    }
    return ImageColumns(Prepare(image));
  }
  // From the index's store when it keeps the maps, else computed once and
  // kept in a bounded cache.
  std::vector<float> CandidateColumns(const ShiftCandidate& c) const {
    if (maps_ && c.reference >= 0) return maps_->Row(static_cast<std::uint64_t>(c.reference));
    {
      std::lock_guard<std::mutex> lock(columns_mutex_);
      const auto it = columns_.find(c.image);
      if (it != columns_.end()) return it->second;
    }
    std::vector<float> columns = ImageColumns(Prepare(c.image));
    // About 200 KB a map at 384 px: a big map's candidates would otherwise
    // pile up over a long run.
    constexpr std::size_t kCachedMaps = 2048;
    std::lock_guard<std::mutex> lock(columns_mutex_);
    if (columns_.size() >= kCachedMaps) columns_.clear();
    columns_.emplace(c.image, columns);
    return columns;
  }

  void Save(const fs::path& dir) const override {
    fs::create_directories(dir);
    const fs::path ckpt = fs::absolute(encoder_->Checkpoint());
    nlohmann::json j = {{"method", "proca"},
                        {"descriptor", NameOf(options_.proca.descriptor)},
                        {"grid", options_.proca.grid},
                        {"input", input_},
                        {"pca_dimension", UsesPca() ? pca_.OutputDimension() : 0},
                        {"place_head", UsesHead()},
                        {"projection", NameOf(options_.proca.projection)},
                        {"whitening_shrinkage", options_.whitening_shrinkage},
                        {"checkpoint", ckpt.string()},
                        {"checkpoint_fingerprint", std::to_string(FileFingerprint(ckpt))},
                        {"variant", encoder_->Spec().variant},
                        {"profile", encoder_->Spec().profile.name}};
    if (Snapshots() > 1) {
      nlohmann::json more = nlohmann::json::array();
      for (std::size_t k = 1; k < encoders_.size(); ++k) {
        const fs::path c = fs::absolute(encoders_[k]->Checkpoint());
        more.push_back({{"checkpoint", c.string()}, {"checkpoint_fingerprint", std::to_string(FileFingerprint(c))}});
      }
      j["more_checkpoints"] = more;
    }
    j["rerank_members"] = rerank_members_;
    if (maps_) {
      j["rerank_maps"] = true;
      fs::copy_file(maps_->path(), dir / kRerankMapFile, fs::copy_options::overwrite_existing);
    }
    if (UsesPca()) {
      FloatMatrix mean{1, pca_.mean.size(), pca_.mean};
      WriteFloatMatrix(dir / "pca-mean.f32", mean);
      WriteFloatMatrix(dir / "pca-projection.f32", pca_.projection);
    }
    WriteFileAtomically(dir / "descriptor.json", j.dump(2) + "\n");
  }

  DescriptorOptions options_;
  std::vector<std::shared_ptr<PlaceEncoder>> encoders_;  // newest first
  std::shared_ptr<PlaceEncoder> encoder_;                // encoders_.front(): the run's spec
  int input_;
  // How many members (first ones) give the re-ranking columns: all, for an
  // index built now; 1, the newest snapshot alone, for one from before
  // they all did (descriptor.json's rerank_members).
  int rerank_members_;
  PcaWhitening pca_;
  // The references' re-ranking columns, in their order: the index's file,
  // or while the index is built, a temporary one (owned, removed with the
  // descriptor).
  std::unique_ptr<RerankMapStore> maps_;
  fs::path owned_maps_file_;
  mutable std::atomic<bool> shifts_asked_{false};
  mutable std::mutex columns_mutex_;
  mutable std::map<fs::path, std::vector<float>> columns_;                // candidates' columns computed here
  mutable std::deque<std::pair<fs::path, std::vector<float>>> recent_queries_;  // the last queries' columns
};

void CheckProcaOptions(const DescriptorOptions& options) {
  if (options.proca.grid < 0) throw InputError("--proca-grid must be 0 (no pooling) or at least 1");
}

// The ranges of the proca options.
void CheckProcaRanges(const DescriptorOptions& options, const OptionChecker& checker) {
  checker.Within("--proca-grid", options.proca.grid, 0, 1024);
  checker.Within("--proca-snapshots", options.proca.snapshots, 1, 64);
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
  std::vector<std::shared_ptr<PlaceEncoder>> encoders;
  for (const fs::path& c : SnapshotCheckpoints(options.proca.model, options.proca.snapshots)) {
    encoders.emplace_back(PlaceEncoder::Load(c, options.threads));
  }
  for (const fs::path& run : options.proca.ensemble) {
    encoders.emplace_back(PlaceEncoder::Load(run, options.threads));
    const std::string differs = ProcaSpecMismatch(encoders.front()->Spec(), encoders.back()->Spec());
    if (!differs.empty()) {
      throw InputError(run.string() + ": --proca-ensemble needs runs of the model --model names: " + differs);
    }
  }
  const int input = options.proca.input > 0 ? options.proca.input : DefaultPlaceTestInput(encoders.front()->Spec());
  auto d = std::make_unique<ProcaDescriptor>(options, std::move(encoders), input);
  if (options.proca.grid > d->Cells()) {
    throw InputError("--proca-grid " + std::to_string(options.proca.grid) + " exceeds the place code's " +
                     std::to_string(d->Cells()) + " cells per side (at --proca-input " + std::to_string(input) + ")");
  }
  // The re-ranking maps go to a temporary file as they come (Save copies
  // it into the index): a big map's would not fit in memory.
  std::unique_ptr<RerankMapWriter> maps;
  if (options.proca.rerank_maps) {
    static std::atomic<int> serial{0};
    d->owned_maps_file_ = fs::temp_directory_path() / ("proca-rerank-maps-" + std::to_string(::getpid()) + "-" +
                                                       std::to_string(serial++) + ".f16");
    maps = std::make_unique<RerankMapWriter>(d->owned_maps_file_, refs.size(), d->ShiftColumnFloats());
  }
  // Batches of images through the network (torch parallelises inside).
  constexpr std::size_t kBatch = 1;
  std::vector<std::vector<float>> raw, columns;
  for (std::size_t i = 0; i < refs.size(); i += kBatch) {
    std::vector<RgbImage> batch;
    for (std::size_t k = i; k < std::min(refs.size(), i + kBatch); ++k) {
      batch.push_back(d->Prepare(refs[k]));
    }
    for (std::vector<float>& r : d->Raw(batch, maps ? &columns : nullptr)) raw.push_back(std::move(r));
    for (const std::vector<float>& c : columns) maps->Append(c);
    if (progress) progress(raw.size(), refs.size());
  }
  if (maps) {
    maps->Finish();
    d->maps_ = std::make_unique<RerankMapStore>(d->owned_maps_file_);
  }
  if (d->UsesPca()) {
    const bool whiten = options.proca.projection == CodeProjection::kWhiten;
    d->pca_ = PcaWhitening::Learn(raw, options.pca_dimension, options.whitening_shrinkage, whiten, whiten);
  }
  out->clear();
  for (std::vector<float>& r : raw) out->push_back(d->Finish(std::move(r)));
  return d;
}

// From a descriptor folder whose descriptor.json is `j`.
std::unique_ptr<GlobalDescriptor> LoadProcaDescriptor(const fs::path& dir, const nlohmann::json& j) {
  DescriptorOptions options;
  options.method = "proca";
  try {
    options.proca.descriptor = ProcaCodeNamed(j.at("descriptor").get<std::string>());
    // Indexes from before the option whitened.
    options.proca.projection = CodeProjectionNamed(j.value("projection", "whiten"));
  } catch (const InputError& e) {
    throw InputError::InFile((dir / "descriptor.json").string(), e.what());
  }
  options.proca.grid = JsonInt(j.at("grid"));
  options.whitening_shrinkage = j.at("whitening_shrinkage").get<double>();
  options.proca.model = j.at("checkpoint").get<std::string>();
  CheckProcaOptions(options);
  const fs::path file = dir / "descriptor.json";
  // The model's checkpoint, then its older snapshots and the ensemble's
  // runs, each as it was when indexed (older_snapshots: indexes from before
  // --proca-ensemble).
  std::vector<std::pair<fs::path, std::string>> checkpoints = {
      {options.proca.model, j.at("checkpoint_fingerprint").get<std::string>()}};
  for (const char* key : {"more_checkpoints", "older_snapshots"}) {
    if (!j.contains(key)) continue;
    for (const nlohmann::json& s : j.at(key)) {
      checkpoints.emplace_back(s.at("checkpoint").get<std::string>(),
                               s.at("checkpoint_fingerprint").get<std::string>());
    }
  }
  std::vector<std::shared_ptr<PlaceEncoder>> encoders;
  for (const auto& [checkpoint, fingerprint] : checkpoints) {
    if (!fs::is_regular_file(checkpoint)) {
      throw InputError::InFile(file.string(), "the PROCA checkpoint it was built with is gone: " + checkpoint.string());
    }
    if (std::to_string(FileFingerprint(checkpoint)) != fingerprint) {
      throw InputError::InFile(file.string(), "built with another model: " + checkpoint.string() +
                                                  " has changed since; rebuild the index");
    }
    encoders.emplace_back(PlaceEncoder::Load(checkpoint));
    const std::string differs = ProcaSpecMismatch(encoders.front()->Spec(), encoders.back()->Spec());
    if (!differs.empty()) {
      throw InputError::InFile(file.string(), "its members are checkpoints of different models: " + differs);
    }
  }
  options.proca.snapshots = static_cast<int>(encoders.size());
  // Indexes from before the option coded at the run's place input.
  options.proca.input = j.value("input", encoders.front()->Spec().PlaceInput());
  if (options.proca.input == 0) throw InputError::InFile(file.string(), "input 0 is not a place input size");
  CheckDescriptorOptions(options, file.string());
  auto d = std::make_unique<ProcaDescriptor>(options, std::move(encoders), options.proca.input);
  if (j.value("place_head", false) != d->UsesHead()) {
    throw InputError::InFile(file.string(), "was built with another kind of compact descriptor; rebuild the index");
  }
  d->rerank_members_ = JsonIntOr(j, "rerank_members", 1);
  if (d->rerank_members_ < 1 || d->rerank_members_ > d->Snapshots()) {
    throw InputError::InFile(file.string(), "rerank_members " + std::to_string(d->rerank_members_) +
                                                " is not between 1 and its " + std::to_string(d->Snapshots()) +
                                                " members");
  }
  if (j.value("rerank_maps", false)) {
    d->maps_ = std::make_unique<RerankMapStore>(dir / kRerankMapFile);
    if (d->maps_->cols() != d->ShiftColumnFloats()) {
      throw InputError::InFile((dir / kRerankMapFile).string(), "its re-ranking maps do not fit the model's place map");
    }
  }
  if (d->UsesPca()) {
    d->pca_.mean = ReadFloatMatrix(dir / "pca-mean.f32").data;
    d->pca_.projection = ReadFloatMatrix(dir / "pca-projection.f32");
    const std::size_t pooled =
        static_cast<std::size_t>(d->Snapshots()) * d->encoder_->Channels() * d->Grid() * d->Grid();
    if (d->pca_.projection.cols != pooled || d->pca_.mean.size() != pooled) {
      throw InputError::InFile(dir.string(), "PCA parameters do not fit the model's pooled code");
    }
  }
  return d;
}

}  // namespace

const DescriptorMethod kProcaMethod = {"proca", CheckProcaRanges, TrainProcaDescriptor, LoadProcaDescriptor};

}  // namespace proca
