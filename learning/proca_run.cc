// The training loop of `proca train`: data, checkpoints, logs and grids
// around ProcaTrainer.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/json_fields.h"
#include "core/text_io.h"
#include "dataset/image_header.h"
#include "dataset/synth/image_files.h"
#include "learning/checkpoint_archive.h"
#include "learning/proca_trainer.h"
#include "learning/proca_training.h"

namespace proca {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string DefaultProcaVariant(bool contrastive_place_term) { return contrastive_place_term ? "all" : "full"; }

ProcaModelSpec SpecFor(const ProcaTrainOptions& options, const TrainingSet& set) {
  const bool contrastive = !set.places.empty() && options.weights.place_contrastive > 0;
  ProcaModelSpec spec;
  spec.profile = ProcaProfileByName(options.profile);
  if (options.batch_pairs > 0) spec.profile.batch_pairs = options.batch_pairs;
  spec.variant = options.variant.empty() ? DefaultProcaVariant(contrastive) : options.variant;
  spec.parts = ProcaPartsOfVariant(spec.variant);
  spec.appearances = set.appearances;
  spec.occlusion_labels = set.occlusion_labels;
  if (!set.occlusion_labels) spec.parts.occlusion = false;  // nothing to learn occlusion from
  // The head learns from place labels only; without them there is none.
  if (contrastive) {
    spec.place_head_channels = options.place.head_channels;
    // The first image stands for the set's size (CMU-Seasons and Nordland folders are uniform).
    const int input = options.place.input_size > 0
                          ? options.place.input_size
                          : DefaultPlaceInput(spec.profile, ShorterImageSide(set.images.at(0).at(0)));
    if (input != spec.profile.crop_size) spec.place_input_size = input;
  }
  return spec;
}

namespace {

std::string CheckpointName(int iteration) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "iter-%08d", iteration);
  return buf;
}

}  // namespace

std::vector<fs::path> Checkpoints(const fs::path& run) {
  std::vector<fs::path> out;
  const fs::path dir = run / "checkpoints";
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.rfind("iter-", 0) == 0 && e.path().extension() == ".pt") {
      out.push_back(e.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

namespace {

// Returns the checkpoint's bytes (the selection copies them).
std::string WriteCheckpoint(const fs::path& run, int iteration, const ProcaTrainer& trainer, const PairSampler& sampler,
                            const PlaceSampler& place_sampler, int keep) {
  torch::serialize::OutputArchive archive;
  trainer.Save(archive);
  archive.write("meta/spec", TextTensor(ProcaModelSpecToJson(trainer.Spec())));
  archive.write("meta/iteration", torch::tensor(static_cast<int64_t>(iteration)));
  archive.write("rng/torch", at::detail::getDefaultCPUGenerator().get_state());
  archive.write("rng/sampler", TextTensor(sampler.State()));
  archive.write("rng/place_sampler", TextTensor(place_sampler.State()));
  const fs::path dir = run / "checkpoints";
  fs::create_directories(dir);
  const fs::path path = dir / (CheckpointName(iteration) + ".pt");
  // Serialized in memory, then written whole: libtorch's file writer
  // aborts the process when a write fails (a full disk) and leaves its
  // temporary behind.
  std::string bytes;
  archive.save_to([&bytes](const void* data, std::size_t n) {
    bytes.append(static_cast<const char*>(data), n);
    return n;
  });
  // The checksum first: a checkpoint is never in place without it.
  WriteFileAtomically(ChecksumFile(path), std::to_string(Fnv1a64(bytes.data(), bytes.size())) + "\n");
  try {
    WriteFileAtomically(path, bytes);
  } catch (...) {
    std::error_code ec;
    fs::remove(ChecksumFile(path), ec);
    throw;
  }
  std::vector<fs::path> all = Checkpoints(run);
  for (std::size_t i = 0; i + keep < all.size(); ++i) {
    fs::remove(all[i]);
    fs::remove(ChecksumFile(all[i]));
  }
  return bytes;
}

// One tile per tensor (3 x S x S in [-1, 1]); undefined tensors are grey.
cv::Mat GridRow(const std::vector<torch::Tensor>& tiles, int size) {
  std::vector<cv::Mat> mats;
  for (const torch::Tensor& t : tiles) {
    cv::Mat m(size, size, CV_8UC3, cv::Scalar(128, 128, 128));
    if (t.defined()) {
      const torch::Tensor hwc =
          t.detach().cpu().add(1.0).mul(127.5).clamp(0, 255).to(torch::kUInt8).permute({1, 2, 0}).contiguous();
      cv::Mat rgb(size, size, CV_8UC3, hwc.data_ptr<std::uint8_t>());
      cv::cvtColor(rgb, m, cv::COLOR_RGB2BGR);
    }
    mats.push_back(m);
  }
  cv::Mat row;
  cv::hconcat(mats, row);
  return row;
}

void WriteGrid(const fs::path& run, int iteration, const ProcaTranslations& t, int size) {
  // x, y | y in x's domain, x in y's domain | cycles | self | rotated x̄' back
  const cv::Mat row = GridRow({t.x, t.y, t.y_in_x, t.x_in_y, t.x_cycle, t.y_cycle, t.x_self, t.y_self,
                               t.x_in_y_rotated},
                              size);
  const fs::path dir = run / "grids";
  fs::create_directories(dir);
  const fs::path png = dir / (CheckpointName(iteration) + ".png");
  synth::WriteEncodedImage(png, ".png", row.cols, row.rows, row.channels(), row.data, row.step[0]);
}

// Keeps the log lines up to `iteration` (a resumed run continues from there).
void TruncateLossLog(const fs::path& log, int iteration) {
  if (!fs::exists(log)) return;
  std::ifstream in(log);
  std::string line, kept;
  while (std::getline(in, line)) {
    try {
      const json j = json::parse(line);
      if (JsonInt(j.at("iteration")) > iteration) break;
    } catch (const json::exception&) {
      break;  // a line cut by an interruption
    }
    kept += line + "\n";
  }
  WriteFileAtomically(log, kept);
}

json OptionsJson(const ProcaTrainOptions& options) {
  const std::vector<std::pair<std::string, double>> weights = options.weights.Named();
  return {{"data", options.data.string()},
          {"iterations", options.iterations},
          {"seed", options.seed},
          {"threads", options.threads},
          {"device", options.device},
          {"subset", {{"first", options.subset.first}, {"last", options.subset.last}}},
          {"select_on", options.selection.share},
          {"weights", json(std::map<std::string, double>(weights.begin(), weights.end()))},
          {"place_supervision",
           {{"enabled", options.labels.enabled},
            {"poses", options.labels.poses.string()},
            {"aligned_frames", options.labels.aligned_frames},
            {"max_distance_m", options.place_rule.max_distance_m},
            {"max_angle_deg", options.place_rule.max_angle_deg},
            {"frames", options.place_rule.frames},
            {"grading", options.place_rule.grading},
            {"places", options.place.places},
            {"temperature", options.place.temperature},
            {"head_channels", options.place.head_channels},
            {"input_size", options.place.input_size},
            {"hard_negative_share", options.place_mining.share},
            {"hard_negative_scale", options.place_mining.scale},
            {"recolour", options.place_recolour.share}}},
          {"optimiser",
           {{"lr", options.optimiser.lr},
            {"betas", {options.optimiser.beta1, options.optimiser.beta2}},
            {"weight_decay", options.optimiser.weight_decay},
            {"place_discriminator_lr", options.optimiser.place_discriminator_lr},
            {"place_discriminator_steps", options.optimiser.place_discriminator_steps},
            {"lr_decay_start", options.optimiser.lr_decay_start}}}};
}

torch::Device DeviceOf(const std::string& name) {
  if (name == "cpu") return torch::kCPU;
  if (name == "cuda") {
    if (!torch::cuda::is_available()) {
      throw InputError("--device cuda: this LibTorch build has no CUDA device available; use --device cpu");
    }
    return torch::kCUDA;
  }
  throw InputError("unknown --device '" + name + "' (known: cpu, cuda)");
}

std::map<std::string, double> Mean(const std::vector<std::map<std::string, double>>& rows) {
  std::map<std::string, double> sum;
  for (const auto& r : rows) {
    for (const auto& [k, v] : r) sum[k] += v / rows.size();
  }
  return sum;
}

}  // namespace

namespace {

// The held-out images' place codes as the contrastive term sees them:
// the place code (or the head's output) of the whole image at the place
// input, flattened and L2-normalised.
std::vector<std::vector<float>> HeldOutCodes(nets::ProcaNetworks& n, const std::vector<RgbImage>& images) {
  torch::NoGradGuard no_grad;
  std::vector<std::vector<float>> out;
  for (std::size_t b = 0; b < images.size(); b += 32) {
    std::vector<const std::uint8_t*> rgb;
    for (std::size_t i = b; i < std::min(images.size(), b + 32); ++i) rgb.push_back(images[i].rgb.data());
    torch::Tensor code = n.place->forward(nets::ImagesToTensor(rgb, images[b].size));
    if (n.place_head) code = n.place_head->forward(code);
    const torch::Tensor e =
        torch::nn::functional::normalize(code.flatten(1), torch::nn::functional::NormalizeFuncOptions().dim(1))
            .contiguous();
    for (int64_t i = 0; i < e.size(0); ++i) {
      const float* p = e[i].data_ptr<float>();
      out.emplace_back(p, p + e.size(1));
    }
  }
  return out;
}

// Scores the trainer's current networks as checkpoint `iteration` and, if
// they are the best so far (ties go to the later), puts `bytes` in place as
// the selected checkpoint before the record names it.
void ScoreCheckpoint(const fs::path& run, int iteration, const std::string& bytes, ProcaTrainer& trainer,
                     const HeldOutSet& held_out, const std::vector<RgbImage>& images, const PlaceRule& rule,
                     SelectionRecord* record, const ProcaTrainCallbacks& callbacks) {
  const double recall = HeldOutRecallAt1(held_out, HeldOutCodes(trainer.Networks(), images), rule);
  record->scores.emplace_back(iteration, recall);
  const bool best = recall >= record->recall;
  const std::string before = record->checkpoint;
  if (best) {
    const std::string name = "selected-" + CheckpointName(iteration) + ".pt";
    const fs::path path = run / "checkpoints" / name;
    WriteFileAtomically(ChecksumFile(path), std::to_string(Fnv1a64(bytes.data(), bytes.size())) + "\n");
    WriteFileAtomically(path, bytes);
    record->checkpoint = name;
    record->iteration = iteration;
    record->recall = recall;
  }
  WriteSelectionRecord(run, *record, held_out, rule);
  if (best && !before.empty() && before != record->checkpoint) {
    std::error_code ec;
    fs::remove(run / "checkpoints" / before, ec);
    fs::remove(ChecksumFile(run / "checkpoints" / before), ec);
  }
  if (callbacks.selection) callbacks.selection(iteration, recall, best);
}

// A new run's folder may hold a selection left by a run that never wrote a
// checkpoint; it must not stand for this one.
void RemoveSelection(const fs::path& run) {
  std::error_code ec;
  fs::remove(SelectionFile(run), ec);
  if (!fs::is_directory(run / "checkpoints")) return;
  for (const auto& e : fs::directory_iterator(run / "checkpoints")) {
    if (e.path().filename().string().rfind("selected-", 0) == 0) fs::remove(e.path(), ec);
  }
}

}  // namespace

fs::path LatestCheckpoint(const fs::path& run) {
  const std::vector<fs::path> all = Checkpoints(run);
  return all.empty() ? fs::path() : all.back();
}

namespace {

// Continues from checkpoint `latest` (opened into `archive`, its header
// `h`): the trainer's weights and optimiser state and the samplers' and
// torch's random streams. Returns the checkpoint's iteration; throws
// InputError naming the file for a checkpoint of another model, one that
// cannot be read, or one already at `iterations`.
int ResumeFrom(const fs::path& latest, torch::serialize::InputArchive& archive, const CheckpointHeader& h,
               const ProcaModelSpec& spec, int iterations, ProcaTrainer* trainer, PairSampler* sampler,
               PlaceSampler* place_sampler) {
  const std::string diff = ProcaSpecMismatch(spec, h.spec);
  if (!diff.empty()) throw InputError(latest.string() + ": checkpoint does not match this run: " + diff);
  try {
    trainer->Load(archive);
    torch::Tensor rng, sampler_state;
    archive.read("rng/torch", rng);
    archive.read("rng/sampler", sampler_state);
    at::Generator generator = at::detail::getDefaultCPUGenerator();
    generator.set_state(rng);
    sampler->SetState(TensorText(sampler_state));
    torch::Tensor place_state;
    if (archive.try_read("rng/place_sampler", place_state)) place_sampler->SetState(TensorText(place_state));
  } catch (const c10::Error& e) {
    const std::string what = e.what_without_backtrace();
    throw InputError(latest.string() + ": checkpoint cannot be loaded (" + what.substr(0, what.find('\n')) + ")");
  } catch (const InputError& e) {
    throw InputError(latest.string() + ": " + e.what());
  }
  if (h.iteration >= iterations) {
    throw InputError(latest.string() + ": the run is already at iteration " + std::to_string(h.iteration) +
                     "; raise --iters to train further");
  }
  return h.iteration;
}

// The settings no run can use, refused before anything is loaded.
void CheckTrainOptions(const ProcaTrainOptions& options) {
  if (options.iterations < 1) throw InputError("--iters must be at least 1");
  if (options.optimiser.lr_decay_start < 0) {
    throw InputError("--lr-decay-start must be 0 (constant rates) or an iteration, got " +
                     std::to_string(options.optimiser.lr_decay_start));
  }
  if (options.checkpoint_every < 1 || options.keep_checkpoints < 1) {
    throw InputError("--checkpoint-every and --keep-checkpoints must be at least 1");
  }
  if (options.place.places < 1 || !(options.place.temperature > 0) || options.place.head_channels < 0) {
    throw InputError("--place-batch must be >= 1, --place-temperature > 0 and --place-head >= 0");
  }
  if (!(options.selection.share >= 0 && options.selection.share <= 0.5)) {
    throw InputError("--select-on must be 0 (no selection) or a share of the route up to 0.5, got " +
                     std::to_string(options.selection.share));
  }
  const int input = options.place.input_size;
  if (input != 0 && (input < 16 || input > 1024 || input % 4 != 0)) {
    throw InputError("--place-input must be a multiple of 4 from 16 to 1024, got " + std::to_string(input));
  }
}

}  // namespace

ProcaTrainSummary TrainProca(const ProcaTrainOptions& options, const ProcaTrainCallbacks& callbacks) {
  CheckTrainOptions(options);
  const torch::Device device = DeviceOf(options.device);
  at::set_num_threads(std::max(1, options.threads));
  TrainingSet set = LoadTrainingSet(options.data, options.subset);
  LoadPlaceLabels(options.labels, &set);
  const bool selecting = options.selection.share > 0;
  // Split before anything samples the set: the held-out stretch is never trained on.
  const HeldOutSet held_out = selecting ? HoldOutForSelection(&set, options.selection.share, options.place_rule)
                                        : HeldOutSet{};
  if (selecting && callbacks.held_out) callbacks.held_out(held_out);
  const fs::path latest = LatestCheckpoint(options.out);
  // A resumed run's checkpoint, opened once: its header gives the variant
  // when none is named, its archive the state ResumeFrom loads.
  torch::serialize::InputArchive archive;
  std::optional<CheckpointHeader> resumed;
  if (options.resume && !latest.empty()) resumed = OpenCheckpoint(latest, &archive);
  const ProcaModelSpec spec = [&] {
    // Resumed without --variant, a run continues its checkpoint's variant
    // (runs before the default became "all" trained "full" by default).
    if (!options.variant.empty() || !resumed) return SpecFor(options, set);
    ProcaTrainOptions same = options;
    same.variant = resumed->spec.variant;
    return SpecFor(same, set);
  }();

  // A mistyped --out with --resume would otherwise start a new run silently.
  if (latest.empty() && options.resume) {
    throw InputError(options.out.string() + ": --resume, but there is no training run here (no checkpoints/iter-*.pt)");
  }
  if (!latest.empty() && !options.resume) {
    throw InputError(options.out.string() + ": already holds a training run (" + latest.filename().string() +
                     "); pass --resume to continue it or choose another --out");
  }
  torch::manual_seed(options.seed);
  ProcaTrainer trainer(spec, options.weights, options.optimiser, device, options.place);
  PairSampler sampler(set, spec.profile, options.seed);
  // Its own stream, so that runs without labels draw exactly what they did.
  // Graded mining draws any place within the scale; binary mining only
  // negatives, which begin at twice the rule.
  const double least_scale = options.place_rule.grading > 0 ? 0 : 2;
  if (!(options.place_mining.share >= 0 && options.place_mining.share <= 1) ||
      !(options.place_mining.scale > least_scale) || !(options.place_rule.grading >= 0) ||
      !(options.place_recolour.share >= 0 && options.place_recolour.share <= 1)) {
    throw InputError("--hard-negatives must be in [0, 1], --hard-negative-scale above 2 (the negatives begin at 2; "
                     "above 0 with --place-grading), --place-grading at least 0 and --place-recolour in [0, 1]");
  }
  PlaceSampler place_sampler(set, spec.PlaceLoad(), spec.PlaceInput(), options.place_rule,
                             options.seed ^ 0x9e3779b97f4a7c15ull, options.place_mining, options.place_recolour);
  const bool contrastive = place_sampler.Anchors() > 0 && options.weights.place_contrastive > 0;
  if (!set.places.empty() && place_sampler.Anchors() == 0) {
    throw InputError(options.data.string() + ": the place labels (" + set.place_source +
                     ") give no image a same-place image in another domain; widen the rule or check the labels");
  }
  const int start = resumed ? ResumeFrom(latest, archive, *resumed, spec, options.iterations, &trainer, &sampler,
                                          &place_sampler)
                            : 0;
  SelectionRecord selection;
  if (start == 0) {
    RemoveSelection(options.out);
  } else {
    // A run selects from its first checkpoint or never: its training data is the split's.
    const std::optional<SelectionRecord> read = ReadSelectionRecord(options.out);
    const bool recorded = read.has_value();
    if (read) selection = *read;
    if (recorded != selecting || (selecting && std::abs(selection.share - options.selection.share) > 1e-12)) {
      throw InputError(options.out.string() + ": the run was trained " +
                       (recorded ? "with --select-on " + std::to_string(selection.share) : "without --select-on") +
                       "; resume it with the same");
    }
  }
  selection.share = options.selection.share;
  fs::create_directories(options.out);
  const fs::path log_path = options.out / "losses.jsonl";
  // Appended to in place: a symlink planted there would be followed out of --out.
  if (fs::is_symlink(log_path)) throw InputError::InFile(log_path.string(), "is a symlink; the loss log must be a file");
  TruncateLossLog(log_path, start);
  if (start == 0) fs::remove(log_path);
  json model = json::parse(ProcaModelSpecToJson(spec));
  model["training"] = OptionsJson(options);
  WriteFileAtomically(options.out / "model.json", model.dump(1) + "\n");

  const std::vector<std::vector<RgbImage>> images = ReadTrainingImages(set, spec.profile.load_size, callbacks.loading);
  // The contrastive term's images at their own size, when it differs.
  std::vector<std::vector<RgbImage>> place_images;
  if (contrastive && spec.PlaceLoad() != spec.profile.load_size) {
    place_images = ReadTrainingImages(set, spec.PlaceLoad(), callbacks.loading);
  }
  const std::vector<RgbImage> held_out_images = [&] {
    std::vector<RgbImage> out;
    for (const HeldOutImage& im : held_out.images) out.push_back(ReadTrainingImage(im.path, spec.PlaceInput()));
    return out;
  }();
  // Interrupted between its checkpoint and its score, the resumed
  // checkpoint is scored now, with the weights it holds.
  if (selecting && start > 0 &&
      std::none_of(selection.scores.begin(), selection.scores.end(), [&](const auto& s) { return s.first == start; })) {
    ScoreCheckpoint(options.out, start, ReadWholeFile(latest), trainer, held_out, held_out_images, options.place_rule, &selection,
                    callbacks);
  }
  std::ofstream log(log_path, std::ios::app);
  ProcaTrainSummary summary;
  summary.first_iteration = start;
  summary.variant = spec.variant;
  summary.place_source = contrastive ? set.place_source : "";
  summary.place_anchors = place_sampler.Anchors();
  if (callbacks.supervision) callbacks.supervision(summary.variant, summary.place_source, summary.place_anchors);
  std::vector<std::map<std::string, double>> first, last;
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&t0] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  for (int it = start + 1; it <= options.iterations; ++it) {
    std::vector<TrainingPair> pairs;
    for (int p = 0; p < spec.profile.batch_pairs; ++p) pairs.push_back(sampler.Next());
    const PlaceBatch places = contrastive ? place_sampler.Next(options.place.places) : PlaceBatch{};
    trainer.ScaleLearningRates(LearningRateScale(options.optimiser, it, options.iterations));
    const std::map<std::string, double> losses = trainer.Step(
        MakeBatch(spec, set, images, pairs, places, place_images.empty() ? nullptr : &place_images));
    // Wall time since this invocation's first iteration: the rate of any
    // stretch of a long run (late denormals would show as a slower tail).
    json line = {{"iteration", it}, {"seconds", elapsed()}};
    for (const auto& [name, value] : losses) {
      if (!std::isfinite(value)) {
        throw InputError("training diverged at iteration " + std::to_string(it) + ": " + name +
                         " is not finite (lower the learning rate or check the data)");
      }
      line[name] = value;
    }
    log << line.dump() << "\n" << std::flush;
    if (first.size() < 20) first.push_back(losses);
    last.push_back(losses);
    if (last.size() > 20) last.erase(last.begin());
    if (options.grid_every > 0 && (it % options.grid_every == 0 || it == options.iterations)) {
      WriteGrid(options.out, it, trainer.LastTranslations(), spec.profile.crop_size);
    }
    if (it % options.checkpoint_every == 0 || it == options.iterations) {
      const std::string bytes = WriteCheckpoint(options.out, it, trainer, sampler, place_sampler, options.keep_checkpoints);
      summary.checkpoint = options.out / "checkpoints" / (CheckpointName(it) + ".pt");
      if (selecting) {
        ScoreCheckpoint(options.out, it, bytes, trainer, held_out, held_out_images, options.place_rule, &selection,
                        callbacks);
      }
    }
    if (callbacks.iteration) callbacks.iteration({it, options.iterations, losses});
  }
  summary.last_iteration = options.iterations;
  summary.seconds = elapsed();
  summary.iterations_per_second = (options.iterations - start) / std::max(1e-9, summary.seconds);
  if (selecting) {
    summary.held_out_images = held_out.images.size();
    summary.held_out_queries = held_out.queries;
    summary.selected = options.out / "checkpoints" / selection.checkpoint;
    summary.selected_iteration = selection.iteration;
    summary.selected_recall = selection.recall;
  }
  summary.first_losses = Mean(first);
  summary.last_losses = Mean(last);
  return summary;
}

}  // namespace proca
