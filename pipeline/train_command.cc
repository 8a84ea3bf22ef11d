// proca train: train PROCA (or an ablation) on appearance domains.
#include <cmath>
#include <memory>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "core/input_error.h"
#include "core/text_io.h"
#include "learning/proca_training.h"
#include "pipeline/commands.h"
#include "pipeline/frame_range.h"
#include "pipeline/option_checks.h"
#include "pipeline/progress_bar.h"
#include "pipeline/path_options.h"

namespace proca {
namespace {

struct TrainCliOptions {
  ProcaTrainOptions train;
  std::string frames;                // "A:B"
  std::vector<std::string> weights;  // NAME=VALUE
  std::filesystem::path report;
  bool paper_losses = false;
};

// The loss weight a user sets with --weight NAME=VALUE.
double* WeightByName(ProcaLossWeights* w, const std::string& name) {
  std::string known;
  for (const auto& [n, p] : w->Named()) {
    if (name == n) return p;
    known += (known.empty() ? "" : ", ") + n;
  }
  throw InputError("--weight: unknown loss '" + name + "' (known: " + known + ")");
}

void ApplyCliOptions(TrainCliOptions* options) {
  for (const std::string& kv : options->weights) {
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos) throw InputError("--weight expects NAME=VALUE, got '" + kv + "'");
    double* w = WeightByName(&options->train.weights, kv.substr(0, eq));
    try {
      *w = std::stod(kv.substr(eq + 1));
    } catch (const std::exception&) {
      throw InputError("--weight " + kv + ": not a number");
    }
    if (!std::isfinite(*w) || *w < 0) throw InputError("--weight " + kv + ": must be finite and >= 0");
  }
  if (options->paper_losses) {
    if (!options->train.labels.poses.empty() || options->train.labels.aligned_frames >= 0) {
      throw InputError("--paper-losses trains without place labels; drop --place-poses / --aligned-frames");
    }
    options->train.labels.enabled = false;
  }
  if (options->train.labels.aligned_frames >= 0) options->train.place_rule.frames = options->train.labels.aligned_frames;
  if (!options->frames.empty()) {
    const FrameRange r = FrameRange::Parse(options->frames, "--frames");
    options->train.subset.first = r.first;
    options->train.subset.last = r.last;
  }
}

std::string LossLine(const std::map<std::string, double>& l) {
  std::string s;
  char buf[64];
  for (const char* k : {"self_reconstruction", "cross_cycle", "place_adversarial", "place_contrastive"}) {
    const auto it = l.find(k);
    if (it == l.end()) continue;
    std::snprintf(buf, sizeof buf, "%s%s %.3f", s.empty() ? "" : " ", k, it->second);
    s += buf;
  }
  return s;
}

int Run(TrainCliOptions& options, const CommandIo& io) {
  ApplyCliOptions(&options);
  const ProcaTrainOptions& t = options.train;
  spdlog::info("train: profile {} on {} -> {}", t.profile, t.data.string(), t.out.string());
  ProgressBar load_bar(io.err, "read images", "images", io.interactive);
  ProcaTrainCallbacks cb;
  cb.supervision = [&](const std::string& variant, const std::string& source, std::size_t anchors) {
    const std::string why = t.variant.empty() ? " (the default for this supervision)" : "";
    if (source.empty()) {
      spdlog::info("train: variant {}{}; no place labels, the paper's losses only", variant, why);
    } else {
      spdlog::info("train: variant {}{}; contrastive place term from {} ({} images with a same-place image in "
                   "another domain)",
                   variant, why, source, anchors);
    }
  };
  std::unique_ptr<ProgressBar> bar;
  int first = -1;
  cb.loading = [&](std::size_t d, std::size_t n) {
    load_bar.Update(d, n);
    if (d == n) load_bar.Finish();
  };
  cb.iteration = [&](const ProcaIteration& it) {
    if (!bar) {  // timed from the end of the first iteration, so the rate is not inflated
      first = it.iteration;
      bar = std::make_unique<ProgressBar>(io.err, "train", "it", io.interactive);
      return;
    }
    bar->SetSuffix(LossLine(it.losses));
    bar->Update(it.iteration - first, it.total - first);
  };
  cb.held_out = [&](const HeldOutSet& h) {
    spdlog::info("train: --select-on holds out {} images of the route's last stretch ({} references, {} queries "
                 "with a same-place reference; {} more left out as the margin)",
                 h.images.size(), h.references, h.queries, h.dropped);
  };
  cb.selection = [&](int iteration, double recall, bool best) {
    spdlog::info("train: checkpoint {} scores held-out R@1 {:.1f}{}", iteration, recall, best ? " (selected)" : "");
  };
  const ProcaTrainSummary s = TrainProca(t, cb);
  if (bar) bar->Finish();
  char line[256];
  std::snprintf(line, sizeof line, "train: iterations %d..%d in %.1f s, %.2f it/s; self-reconstruction L1 %.4f -> %.4f\n",
                s.first_iteration + 1, s.last_iteration, s.seconds, s.iterations_per_second,
                s.first_losses.count("self_reconstruction") ? s.first_losses.at("self_reconstruction") : 0.0,
                s.last_losses.count("self_reconstruction") ? s.last_losses.at("self_reconstruction") : 0.0);
  io.err << line;
  if (!options.report.empty()) {
    nlohmann::json r = {{"first_iteration", s.first_iteration},
                              {"last_iteration", s.last_iteration},
                              {"seconds", s.seconds},
                              {"iterations_per_second", s.iterations_per_second},
                              {"checkpoint", s.checkpoint.string()},
                              {"place_supervision", s.place_source},
                              {"place_anchors", s.place_anchors},
                              {"first_losses", s.first_losses},
                              {"last_losses", s.last_losses},
                              {"profile", t.profile},
                              {"variant", s.variant},
                              {"threads", t.threads}};
    if (!s.selected.empty()) {
      r["selection"] = {{"held_out_images", s.held_out_images},
                        {"held_out_queries", s.held_out_queries},
                        {"checkpoint", s.selected.string()},
                        {"iteration", s.selected_iteration},
                        {"recall_at_1", s.selected_recall}};
    }
    WriteFileAtomically(options.report, r.dump(1) + "\n");
  }
  io.out << "wrote " << s.checkpoint.string() << '\n';
  if (!s.selected.empty()) {
    std::snprintf(line, sizeof line, "selected %s (held-out R@1 %.1f on %zu queries)\n", s.selected.string().c_str(),
                  s.selected_recall, s.held_out_queries);
    io.out << line;
  }
  return 0;
}

}  // namespace

void AddTrainCommand(CLI::App& app, CommandAction* run) {
  auto options = std::make_shared<TrainCliOptions>();
  ProcaTrainOptions& t = options->train;
  CLI::App* cmd = app.add_subcommand("train", "Train PROCA (place, appearance and occlusion codes) with LibTorch");
  Reads(cmd->add_option("--data", t.data,
                  "Training data: the PROCA layout (label .json + train<X>[O] folders, e.g. a synth "
                  "output's training/) or one folder per appearance domain"))
      ->required();
  Writes(cmd->add_option("--out", t.out, "Run folder (checkpoints, losses.jsonl, grids)"))->required();
  cmd->add_option("--profile", t.profile, "Network and input sizes")
      ->check(CLI::IsMember({"cpu", "paper"}))
      ->capture_default_str();
  cmd->add_option("--variant", t.variant,
                  "full (PROCA), A (no anti-occlusion), O (no appearance), all (no disentanglement); default: all "
                  "with place labels (measured best for retrieval), full with --paper-losses or without labels")
      ->check(CLI::IsMember({"full", "A", "O", "all"}));
  cmd->add_option("--batch-pairs", t.batch_pairs, "Unpaired pairs per iteration (0: the profile's, 1)")
      ->capture_default_str()
      ->check(AtLeast(0));
  cmd->add_option("--iters", t.iterations, "Total iterations (a resumed run continues up to this)")
      ->capture_default_str()
      ->check(AtLeast(1));
  cmd->add_flag("--resume", t.resume, "Continue the run in --out from its newest checkpoint");
  cmd->add_option("--checkpoint-every", t.checkpoint_every,
                  "Iterations between checkpoints")->capture_default_str()->check(AtLeast(1));
  cmd->add_option("--keep-checkpoints", t.keep_checkpoints,
                  "Checkpoints kept")->capture_default_str()->check(AtLeast(1));
  cmd->add_option("--grid-every", t.grid_every,
                  "Iterations between PNG grids (0: none)")->capture_default_str()->check(AtLeast(0));
  cmd->add_option("--device", t.device, "cpu or cuda")->capture_default_str();
  cmd->add_option("--threads", t.threads,
                  "CPU threads (at::set_num_threads)")->capture_default_str()->check(AtLeast(1));
  cmd->add_option("--seed", t.seed, "Seed of the weights and the sampling")->capture_default_str();
  cmd->add_option("--frames", options->frames,
                  "FIRST:LAST: train on these sorted positions of each domain folder only (hold the rest out)");
  cmd->add_option("--select-on", t.selection.share,
                  "Hold out this share of the training route (its last stretch) and keep the checkpoint whose "
                  "place codes retrieve it best as the run's model (0: none, the newest checkpoint)")
      ->capture_default_str()
      ->check(Within(0.0, 0.5));
  cmd->add_option("--lr", t.optimiser.lr, "Adam learning rate of the encoders, generator and image discriminators")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_option("--place-lr", t.optimiser.place_discriminator_lr, "Adam learning rate of D_p")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_option("--lr-decay-start", t.optimiser.lr_decay_start,
                  "Iteration from which every learning rate decays linearly towards 0 at --iters (0: constant)")
      ->capture_default_str()
      ->check(AtLeast(0));
  cmd->add_option("--weight-decay", t.optimiser.weight_decay, "Adam's (L2) weight decay of every network")
      ->capture_default_str()
      ->check(AtLeast(0));
  cmd->add_option("--weight", options->weights, "NAME=VALUE: a loss weight (repeatable), e.g. geometry=10");
  Reads(cmd->add_option("--place-poses", t.labels.poses,
                  "Pose list (CMU ground-truth format, bare names) of the training images for the contrastive "
                  "place term (default: DATA/ground-truth-training-images.txt when present)"));
  cmd->add_option("--aligned-frames", t.labels.aligned_frames,
                  "Domain folders whose k-th images show one place (Nordland): label by frame, same place "
                  "within +-N frames")
      ->check(AtLeast(0));
  cmd->add_flag("--paper-losses", options->paper_losses,
                "The paper's losses only: no place labels, no contrastive place term");
  cmd->add_option("--place-distance", t.place_rule.max_distance_m, "Same place: centres within this many metres")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_option("--place-angle", t.place_rule.max_angle_deg, "Same place: viewing directions within this angle (deg)")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_option("--place-grading", t.place_rule.grading,
                  "Graded contrastive targets of this width (in units of the place rule): nearer same-place "
                  "images must come out more similar (0: every positive alike)")
      ->capture_default_str()
      ->check(AtLeast(0.0));
  cmd->add_option("--place-batch", t.place.places, "Places per contrastive batch (two images each)")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_option("--place-temperature", t.place.temperature, "Temperature of the contrastive place term")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_option("--place-head", t.place.head_channels,
                  "Channels of the learned place head (1x1 convolution) whose output is the compact descriptor "
                  "(0: none; the term then acts on the place code)")
      ->capture_default_str()
      ->check(AtLeast(0));
  cmd->add_option("--place-input", t.place.input_size,
                  "Side of the square images of the contrastive term and of the place code as a descriptor "
                  "(0: the profile's, 128 for cpu and the crop size for paper; the translation losses keep "
                  "the crop size)")
      ->capture_default_str()
      ->check(AtLeast(0));
  cmd->add_option("--hard-negatives", t.place_mining.share,
                  "Share of the contrastive batch's anchors drawn as hard negatives of another anchor: a place "
                  "just beyond the negative distance, viewing the same way; with --place-grading any place within "
                  "the scale (0: uniform anchors)")
      ->capture_default_str()
      ->check(Within(0.0, 1.0));
  cmd->add_option("--hard-negative-scale", t.place_mining.scale,
                  "Hard negatives lie within this many times --place-distance (or the aligned frames)")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_option("--place-recolour", t.place_recolour.share,
                  "Share of the contrastive batch's images given one colour region repainted in a random colour "
                  "(seasons repaint whole materials; 0: none)")
      ->capture_default_str()
      ->check(Within(0.0, 1.0));
  Writes(cmd->add_option("--report", options->report, "Write a JSON summary (it/s, losses) here"));
  cmd->callback([run, options] { *run = [options](const CommandIo& io) { return Run(*options, io); }; });
}

}  // namespace proca
