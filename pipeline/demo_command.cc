// proca demo: the whole pipeline on the embedded synthetic benchmark, as a
// sequence of ordinary proca commands run in-process — synth, a map per
// slice, PROCA and All codes + place term trained (PROCA-A and PROCA-O too with
// --ablations), indexes, localization in refine, copy and rig + sequence
// modes, the COLMAP peer, the three tables, figures and index.html.
// Every stage has an output that its command writes last and atomically; a
// re-run skips stages whose output exists, and the commands themselves
// resume inside a stage (map steps, training checkpoints, localize logs).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "core/input_error.h"
#include "core/text_io.h"
#include "dataset/cmu_dataset.h"
#include "dataset/pose_list_io.h"
#include "dataset/synth/synth.h"
#include "learning/proca_training.h"
#include "mapping/map_builder.h"
#include "mapping/map_store.h"
#include "pipeline/cli.h"
#include "pipeline/commands.h"
#include "pipeline/figures.h"
#include "pipeline/html_report.h"
#include "pipeline/localize_log.h"
#include "pipeline/option_checks.h"
#include "pipeline/version.h"
#include "pipeline/path_options.h"
#include "pipeline/view.h"
#include "retrieval/global_descriptor.h"

namespace proca {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct DemoOptions {
  fs::path out = "proca-demo";
  std::string preset = "small";
  int seed = 1;
  int train_seed = -1;        // the trainings' seed; -1: `seed`
  int iters = 1500;           // PROCA and "all"
  bool ablations = false;     // also PROCA-A and PROCA-O
  int ablation_iters = 500;   // theirs
  double lr = 5e-4, place_lr = 2e-4;
  int query_stride = 2;
  std::string colmap_slice = "first";  // first | N | none
  int colmap_retrieved = 10, colmap_words = 1024, colmap_vocabulary_images = 100;
  int sequential_overlap = 10;
  // PROCA's indexes code images at this side (0: proca index's default,
  // three times the run's place input: 384 px). 640 measured best over the
  // six slices of two worlds (mean R@1 84.7 against 83.1 at 384).
  int proca_input = 640;
  // The All-codes code is two runs' codes side by side: its own and a second
  // run's trained with --place-recolour this share (0: its own alone). The
  // members fail on different queries: over a world's three slices the
  // pair's mean R@1 was 90.9 and 90.8 on two worlds, its plain member's
  // 86.8 and 82.6, its repainted one's 88.5 and 82.9 (index-and-recall.md).
  double recolour_member = 0.5;
  int threads = 2;
};

struct Variant {
  const char* id;     // proca train --variant
  const char* label;  // table row
  bool ablation;      // trained only with --ablations, for --ablation-iters
};
constexpr Variant kVariants[] = {
    {"full", "PROCA", false}, {"A", "PROCA-A", true}, {"O", "PROCA-O", true}, {"all", "All codes + place term", false}};

// PROCA's candidates re-ranked by the aligned place maps: the top 5, those
// within localize's default radius (2 m) of the top-1.
constexpr int kDemoRerank = 5;

double Seconds(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

std::string Fixed(double v, int digits) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw InputError::InFile(p.string(), "cannot read");
  json j = json::parse(in, nullptr, false);
  if (j.is_discarded()) throw InputError::InFile(p.string(), "is not JSON");
  return j;
}

// Copy mode of a localize log: each query takes the pose of its best
// candidate from the query's own camera (the paper searches within one
// camera; CMU's two cameras look to opposite sides, so the other camera's
// image of the same place is a wrong pose). A query whose candidates are
// all of the other camera gets no pose and counts as not localized.
std::vector<NamedPose> CopyPoses(const fs::path& log, const ReferenceMap& map) {
  std::map<std::string, const MapImage*> by_name;
  for (const MapImage& im : map.images) by_name.emplace(im.name, &im);
  std::vector<NamedPose> out;
  for (const LoggedRetrieval& r : ReadLoggedRetrievals(log)) {
    const std::string camera = CameraIdOfImage(r.query);
    for (const std::string& c : r.candidates) {
      if (CameraIdOfImage(c) != camera) continue;
      const auto it = by_name.find(c);
      if (it == by_name.end()) throw InputError::AtLine(log.string(), r.line, "candidate " + c + " is not in the map");
      out.push_back({r.query, it->second->pose});
      break;
    }
  }
  return out;
}

class Demo {
 public:
  Demo(const DemoOptions& options, const CommandIo& io) : options_(options), io_(io) {}

  int Run();

 private:
  struct Method {
    std::string id, label;
    std::vector<std::string> index_args;  // proca index's retrieval options
    bool sequence = false;                // also localized with --sequence --rig
    std::vector<std::string> localize_args = {};  // proca localize's extra options
    // Also localized without localize_args (PROCA's rows without --rerank:
    // the other retrievals have no re-ranking, so both are reported).
    bool also_plain = false;
  };
  void Synthesize();
  void BuildMaps();
  void Train();
  std::vector<Method> BuildIndexes();
  void Localize(const std::vector<Method>& methods, std::vector<std::string>* eval_args);
  void RunColmapPeer();
  void WriteView(const fs::path& report_dir);
  void WriteReport(std::chrono::steady_clock::time_point t_all);

  // Runs `proca args...` unless `done` exists; records the stage's time.
  void Stage(const std::string& group, const std::string& name, const fs::path& done, std::vector<std::string> args) {
    Stage(group, name, done, [&] { return fs::exists(done); }, std::move(args));
  }
  void Stage(const std::string& group, const std::string& name, const fs::path& output,
             const std::function<bool()>& finished, std::vector<std::string> args);
  void WriteStageLog() const;
  // Reused stages are only valid for the options they ran with: a demo
  // folder keeps them in demo-options.json and refuses other ones.
  void CheckOptionsOfEarlierRun() const;

  fs::path Dir(const std::string& sub) const { return options_.out / sub; }
  std::string Str(const fs::path& p) const { return p.string(); }
  std::string Threads() const { return std::to_string(options_.threads); }
  int TrainSeed() const { return options_.train_seed >= 0 ? options_.train_seed : options_.seed; }
  std::string Stride() const { return std::to_string(options_.query_stride); }
  fs::path RecolourMember() const { return Dir("runs") / "all-recolour"; }
  // Whether variant `v` is coded together with RecolourMember() (trained beside it).
  bool Paired(const Variant& v) const { return std::string(v.id) == "all" && options_.recolour_member > 0; }
  // A variant's table row; a pair says so, so that no reader takes it for one run.
  std::string Label(const Variant& v) const { return std::string(v.label) + (Paired(v) ? " (pair)" : ""); }
  // PROCA and All codes always (the figures compare them), PROCA-A and
  // PROCA-O with --ablations.
  std::vector<Variant> Variants() const {
    std::vector<Variant> v;
    for (const Variant& x : kVariants) {
      if (!x.ablation || options_.ablations) v.push_back(x);
    }
    return v;
  }

  const DemoOptions& options_;
  const CommandIo& io_;
  json stages_ = json::array();
  json earlier_stages_ = json::array();             // an earlier run's demo-stages.json
  std::map<std::string, double> earlier_seconds_;  // by stage, from it
  std::map<std::string, double> group_seconds_;
  int stage_number_ = 0;
  std::vector<int> slices_;
  int colmap_slice_ = -1;  // none
  std::vector<std::vector<std::string>> time_rows_;  // method, median ms per query per slice
  std::vector<HtmlSection> sections_;                // of the page, before the tables and figures
};

void Demo::Stage(const std::string& group, const std::string& name, const fs::path& done,
                 const std::function<bool()>& finished, std::vector<std::string> args) {
  ++stage_number_;
  if (finished()) {
    // A reused stage keeps the time it took when it ran, so the stage costs
    // stay those of a whole run (0 when it ran outside the demo).
    const auto it = earlier_seconds_.find(name);
    const double earlier = it == earlier_seconds_.end() ? 0.0 : it->second;
    io_.err << "demo [" << stage_number_ << "] " << name << ": reused (" << done.string() << ")\n";
    stages_.push_back({{"group", group}, {"stage", name}, {"seconds", earlier}, {"reused", true}});
    group_seconds_[group] += earlier;
    return;
  }
  io_.err << "demo [" << stage_number_ << "] " << name << "\n";
  args.insert(args.begin(), "proca");
  const auto t0 = std::chrono::steady_clock::now();
  const int code = RunCli(args, io_.out, io_.err);
  const double s = Seconds(t0);
  if (code != 0) {
    std::string cmd;
    for (const std::string& a : args) cmd += (cmd.empty() ? "" : " ") + a;
    throw InputError("demo: stage '" + name + "' failed (exit " + std::to_string(code) + "): " + cmd +
                     "; re-running the demo reuses the stages that finished");
  }
  if (!finished()) throw std::logic_error("demo: stage '" + name + "' did not write " + done.string());
  group_seconds_[group] += s;
  stages_.push_back({{"group", group}, {"stage", name}, {"seconds", s}, {"reused", false}});
  io_.err << "demo [" << stage_number_ << "] " << name << ": " << Fixed(s, 1) << " s\n";
  WriteStageLog();
}

void Demo::WriteStageLog() const {
  // Stages this run has not reached yet keep their earlier entries, so an
  // interrupted re-run does not forget what they cost.
  json all = stages_;
  std::set<std::string> seen;
  for (const json& st : stages_) seen.insert(st.value("stage", ""));
  for (const json& st : earlier_stages_) {
    if (!seen.count(st.value("stage", ""))) all.push_back(st);
  }
  WriteFileAtomically(options_.out / "demo-stages.json", json{{"stages", all}}.dump(1) + "\n");
}

void Demo::CheckOptionsOfEarlierRun() const {
  const json now = {{"preset", options_.preset},
                    {"seed", options_.seed},
                    {"train_seed", TrainSeed()},
                    {"iters", options_.iters},
                    {"ablation_iters", options_.ablation_iters},
                    {"lr", options_.lr},
                    {"place_lr", options_.place_lr},
                    {"query_stride", options_.query_stride},
                    {"colmap_slice", options_.colmap_slice},
                    {"colmap_retrieved", options_.colmap_retrieved},
                    {"colmap_words", options_.colmap_words},
                    {"colmap_vocabulary_images", options_.colmap_vocabulary_images},
                    {"sequential_overlap", options_.sequential_overlap},
                    {"proca_input", options_.proca_input},
                    {"recolour_member", options_.recolour_member}};
  // What a folder of a demo from before an option was added ran with.
  const json implied = {{"proca_input", 0}, {"recolour_member", 0.0}};
  const fs::path file = options_.out / "demo-options.json";
  if (fs::exists(file)) {
    json before = ReadJson(file);
    for (const auto& [key, value] : implied.items()) {
      if (!before.contains(key)) before[key] = value;
    }
    if (!before.contains("train_seed") && before.contains("seed")) before["train_seed"] = before["seed"];
    for (const auto& [key, value] : now.items()) {
      if (before.contains(key) && before[key] != value) {
        std::string option = key;
        std::replace(option.begin(), option.end(), '_', '-');
        throw InputError::InFile(options_.out.string(), "holds a demo run with --" + option + " " + before[key].dump() +
                                                      " (now " + value.dump() +
                                                      "); give another --out, or delete the folder to start afresh");
      }
    }
  }
  WriteFileAtomically(file, now.dump(1) + "\n");
}

int Demo::Run() {
  const auto t_all = std::chrono::steady_clock::now();
  {
    // proca index's own check of the size, before any stage runs rather
    // than at the first index.
    DescriptorOptions index;
    index.method = "proca";
    index.proca.input = options_.proca_input;
    CheckDescriptorOptions(index, "");
  }
  fs::create_directories(options_.out);
  CheckOptionsOfEarlierRun();
  if (fs::exists(options_.out / "demo-stages.json")) {
    earlier_stages_ = ReadJson(options_.out / "demo-stages.json").value("stages", json::array());
    for (const json& st : earlier_stages_) earlier_seconds_[st.value("stage", "")] = st.value("seconds", 0.0);
  }
  spdlog::info("demo: preset {}, seed {}, into {}; PROCA {} it, {}, every {} query", options_.preset, options_.seed,
               options_.out.string(), options_.iters,
               options_.ablations ? "PROCA-A and PROCA-O " + std::to_string(options_.ablation_iters) + " it" : "no ablations",
               options_.query_stride);
  Synthesize();
  BuildMaps();
  Train();
  const std::vector<Method> methods = BuildIndexes();
  std::vector<std::string> eval_args = {"eval", "--dataset", Str(Dir("data")), "--query-stride", Stride()};
  Localize(methods, &eval_args);
  fs::create_directories(Dir("report"));
  RunColmapPeer();
  // The tables (always recomputed: they are cheap and follow the poses).
  eval_args.insert(eval_args.end(), {"--out", Str(Dir("report") / "tables")});
  eval_args.insert(eval_args.begin(), "proca");
  io_.err << "demo: the paper's three tables\n";
  if (RunCli(eval_args, io_.out, io_.err) != 0) throw InputError("demo: eval failed");
  WriteReport(t_all);
  return 0;
}

// 1. The benchmark, and the slice the COLMAP peer runs on (checked before
// the long stages, not after them).
void Demo::Synthesize() {
  const fs::path data = Dir("data");
  const fs::path manifest = data / "synth-manifest.json";
  Stage("synth", "synth " + options_.preset, manifest,
        [&] { return fs::exists(manifest) && ReadJson(manifest).value("complete", false); },
        {"synth", "--preset", options_.preset, "--seed", std::to_string(options_.seed), "--out", Str(data), "--threads", Threads()});
  slices_ = CmuDataset::Open(data).SliceNumbers();
  if (options_.colmap_slice == "first") {
    colmap_slice_ = slices_.front();
  } else if (options_.colmap_slice != "none") {
    try {
      std::size_t used = 0;
      colmap_slice_ = std::stoi(options_.colmap_slice, &used);
      if (used != options_.colmap_slice.size()) colmap_slice_ = -1;
    } catch (const std::exception&) {
      colmap_slice_ = -1;
    }
    if (std::find(slices_.begin(), slices_.end(), colmap_slice_) == slices_.end()) {
      throw InputError("--colmap-slice " + options_.colmap_slice + ": the " + options_.preset + " preset has no such slice");
    }
  }
}

// 2. A reference map per slice.
void Demo::BuildMaps() {
  for (int s : slices_) {
    const fs::path map = Dir("maps") / ("slice" + std::to_string(s));
    Stage("maps", "map slice " + std::to_string(s), map / "report.json",
          {"map", "--dataset", Str(Dir("data")), "--slice", std::to_string(s), "--out", Str(map), "--threads", Threads(),
           "--sequential-overlap", std::to_string(options_.sequential_overlap)});
  }
}

// 3. PROCA and its ablations (and the All-codes run's recoloured member).
void Demo::Train() {
  for (const Variant& v : Variants()) {
    const int iters = v.ablation ? options_.ablation_iters : options_.iters;
    const auto train = [&](const std::string& label, const fs::path& run, std::vector<std::string> extra) {
      const fs::path report = run.string() + ".json";
      std::vector<std::string> args = {"train",   "--data",     Str(Dir("data") / "training"),   "--out",
                                       Str(run),  "--variant",  v.id,                     "--iters",
                                       std::to_string(iters),   "--lr",                   Fixed(options_.lr, 6),
                                       "--place-lr", Fixed(options_.place_lr, 6), "--threads", Threads(),
                                       "--seed",  std::to_string(TrainSeed()), "--grid-every", std::to_string(std::max(1, iters / 6)),
                                       "--checkpoint-every", std::to_string(std::max(1, iters / 6)), "--report", Str(report)};
      args.insert(args.end(), extra.begin(), extra.end());
      if (!LatestCheckpoint(run).empty()) args.push_back("--resume");
      Stage("training", "train " + label + " (" + std::to_string(iters) + " it)", report, args);
    };
    train(v.label, Dir("runs") / v.id, {});
    if (Paired(v)) {
      train("the All-codes recoloured member", RecolourMember(),
            {"--place-recolour", Fixed(options_.recolour_member, 3)});
    }
  }
}

// 4. Indexes: each run's compact place codes, and DenseVLAD.
std::vector<Demo::Method> Demo::BuildIndexes() {
  std::vector<Method> methods;
  for (const Variant& v : Variants()) {
    Method m{std::string("proca-") + v.id, Label(v),
             {"--retrieval", "proca", "--model", Str(Dir("runs") / v.id), "--rerank-maps"}, !v.ablation,
             {"--rerank", std::to_string(kDemoRerank)}, !v.ablation};
    if (Paired(v)) {
      m.index_args.insert(m.index_args.end(), {"--proca-ensemble", Str(RecolourMember())});
    }
    if (options_.proca_input > 0) {
      m.index_args.insert(m.index_args.end(), {"--proca-input", std::to_string(options_.proca_input)});
    }
    methods.push_back(m);
  }
  methods.push_back({"densevlad", "DenseVLAD", {"--retrieval", "densevlad"}, true});
  for (const Method& m : methods) {
    for (int s : slices_) {
      const fs::path idx = Dir("indexes") / (m.id + "-slice" + std::to_string(s));
      std::vector<std::string> args = {"index", "--map", Str(Dir("maps") / ("slice" + std::to_string(s))), "--out",
                                       Str(idx)};
      args.insert(args.end(), m.index_args.begin(), m.index_args.end());
      Stage("indexes", "index " + m.label + " slice " + std::to_string(s), idx / "manifest.json", args);
    }
  }
  return methods;
}

// 5. Localization per method and slice in refine mode; the copy rows take
// the best same-camera candidate of the same retrieval (what `localize
// --mode copy --same-camera` computes whenever one is in the top 10), so
// the queries are not encoded twice. Every PROCA run but the ablations,
// and DenseVLAD, also run with --sequence --rig. Then one submission per
// method and mode over all slices, added to `eval_args`.
void Demo::Localize(const std::vector<Method>& methods, std::vector<std::string>* eval_args) {
  std::map<int, ReferenceMap> maps;
  for (int s : slices_) maps.emplace(s, LoadReferenceMap(MapStorePath(Dir("maps") / ("slice" + std::to_string(s)))));
  for (const Method& m : methods) {
    std::vector<NamedPose> refined, copied, sequenced, refined_plain, copied_plain;
    std::vector<double> refine_ms, retrieval_ms, sequence_ms, refine_plain_ms, retrieval_plain_ms;
    for (int s : slices_) {
      const std::string sn = std::to_string(s);
      const auto localize = [&](const std::string& name, const std::string& label, bool sequence,
                                bool extra = true) {
        const fs::path poses = Dir("poses") / (m.id + "-" + name + "-slice" + sn + ".txt");
        const fs::path report = Dir("poses") / (m.id + "-" + name + "-slice" + sn + ".json");
        std::vector<std::string> args = {"localize", "--map", Str(Dir("maps") / ("slice" + sn)), "--dataset",
                                         Str(Dir("data")), "--slice", sn, "--retrieval", "index", "--index",
                                         Str(Dir("indexes") / (m.id + "-slice" + sn)), "--mode", "refine",
                                         "--query-stride", Stride(), "--threads", Threads(), "--out", Str(poses),
                                         "--report", Str(report)};
        if (sequence) args.insert(args.end(), {"--sequence", "--rig"});
        if (extra) args.insert(args.end(), m.localize_args.begin(), m.localize_args.end());
        Stage("localize", "localize " + m.label + label + " slice " + sn, report, args);
        return std::pair{poses, ReadJson(report)["median_seconds"]};
      };
      // A refine run and the copy rows taken from its log.
      const auto refine_and_copy = [&](const std::string& name, const std::string& label, bool extra,
                                       const std::string& copy_name, std::vector<NamedPose>* r,
                                       std::vector<NamedPose>* c, std::vector<double>* r_ms,
                                       std::vector<double>* c_ms) {
        const auto [poses, medians] = localize(name, label, false, extra);
        const std::vector<NamedPose> p = ReadSubmission(poses);
        r->insert(r->end(), p.begin(), p.end());
        r_ms->push_back(1000 * medians.value("total", 0.0));
        c_ms->push_back(1000 * medians.value("retrieval", 0.0));
        const std::vector<NamedPose> copy = CopyPoses(fs::path(poses.string() + ".jsonl"), maps.at(s));
        WriteSubmission(Dir("poses") / (m.id + "-" + copy_name + "-slice" + sn + ".txt"), copy);
        c->insert(c->end(), copy.begin(), copy.end());
      };
      refine_and_copy("refine", "", true, "copy", &refined, &copied, &refine_ms, &retrieval_ms);
      if (m.also_plain) {
        refine_and_copy("refine-plain", ", no re-ranking", false, "copy-plain", &refined_plain, &copied_plain,
                        &refine_plain_ms, &retrieval_plain_ms);
      }
      if (m.sequence) {
        const auto [seq_poses, seq_medians] = localize("rig-sequence", ", rig + sequence", true);
        const std::vector<NamedPose> q = ReadSubmission(seq_poses);
        sequenced.insert(sequenced.end(), q.begin(), q.end());
        sequence_ms.push_back(1000 * seq_medians.value("total", 0.0));
      }
    }
    std::vector<std::tuple<std::string, std::vector<NamedPose>*, std::vector<double>*>> rows = {
        {"refine", &refined, &refine_ms}, {"copy", &copied, &retrieval_ms}};
    if (m.also_plain) {
      rows.emplace_back("refine-plain", &refined_plain, &refine_plain_ms);
      rows.emplace_back("copy-plain", &copied_plain, &retrieval_plain_ms);
    }
    if (m.sequence) rows.emplace_back("rig-sequence", &sequenced, &sequence_ms);
    const std::map<std::string, std::string> suffix = {{"refine", " + refine"},
                                                       {"copy", ", copy"},
                                                       {"refine-plain", " + refine, no re-ranking"},
                                                       {"copy-plain", ", copy, no re-ranking"},
                                                       {"rig-sequence", " + refine, rig + sequence"}};
    for (const auto& [mode, poses, ms] : rows) {
      const fs::path merged = Dir("poses") / (m.id + "-" + mode + ".txt");
      WriteSubmission(merged, *poses);
      const std::string label = m.label + suffix.at(mode);
      eval_args->insert(eval_args->end(), {"--poses", Str(merged), "--label", label});
      std::string per_slice;
      for (double t : *ms) per_slice += (per_slice.empty() ? "" : ", ") + Fixed(t, 0);
      time_rows_.push_back({label, per_slice});
    }
  }
}

// 6. The COLMAP peer on one slice (its vocabulary tree is a per-map cost
// of minutes; see the README), scored beside proca on the same queries.
void Demo::RunColmapPeer() {
  if (colmap_slice_ < 0) return;
  const fs::path report_dir = Dir("report");
  const std::string sn = std::to_string(colmap_slice_);
  const fs::path poses = Dir("colmap") / ("slice" + sn + ".txt");
  const fs::path report = Dir("colmap") / ("slice" + sn + ".json");
  Stage("colmap", "COLMAP peer slice " + sn, report,
        {"baseline", "colmap", "--map", Str(Dir("maps") / ("slice" + sn)), "--dataset", Str(Dir("data")), "--slice", sn,
         "--query-stride", Stride(), "--retrieved-images", std::to_string(options_.colmap_retrieved), "--visual-words",
         std::to_string(options_.colmap_words), "--vocabulary-images", std::to_string(options_.colmap_vocabulary_images),
         "--threads", Threads(), "--out", Str(poses), "--report", Str(report)});
  const json colmap_report = ReadJson(report);
  // Recomputed every run, like the paper's tables: cheap, and it must
  // follow proca's poses when they were localized again.
  const std::vector<std::string> eval = {
      "proca", "eval", "--dataset", Str(Dir("data")), "--slices", sn, "--query-stride", Stride(), "--poses", Str(poses),
      "--label", "COLMAP (vocab tree + image_registrator)", "--poses",
      Str(Dir("poses") / ("proca-full-refine-slice" + sn + ".txt")), "--label", "PROCA + refine", "--poses",
      Str(Dir("poses") / ("proca-all-refine-slice" + sn + ".txt")), "--label", Label(kVariants[3]) + " + refine", "--poses",
      Str(Dir("poses") / ("densevlad-refine-slice" + sn + ".txt")), "--label", "DenseVLAD + refine", "--out",
      Str(report_dir / "colmap-tables")};
  io_.err << "demo: the COLMAP peer beside proca, slice " << sn << "\n";
  if (RunCli(eval, io_.out, io_.err) != 0) throw InputError("demo: eval of the COLMAP peer failed");
  time_rows_.push_back({"COLMAP peer (slice " + sn + ")",
                       Fixed(1000 * colmap_report.value("seconds_per_query", 0.0), 0) + " (+ " +
                           Fixed(colmap_report.value("vocabulary_seconds", 0.0), 0) + " s tree)"});
  sections_.push_back({"The COLMAP peer, slice " + sn,
                      "<p>" + std::to_string(colmap_report.value("registered", 0)) + " of " +
                          std::to_string(colmap_report.value("queries", 0)) +
                          " queries registered. Same queries, proca's rows from the runs above.</p>\n" +
                          EvalTablesHtml(report_dir / "colmap-tables.json")});
}

// The 3D view (report/view/): every slice's map, and the refine and rig +
// sequence rows of PROCA, All codes and DenseVLAD. Without three.js the
// report goes without it.
void Demo::WriteView(const fs::path& report_dir) {
  if (!fs::is_regular_file(ThreeJsFolder() / "three.min.js")) {
    spdlog::warn("demo: no 3D view in the report: three.js is not installed (libjs-three)");
    return;
  }
  ViewOptions vo;
  vo.dataset = Dir("data");
  vo.out = report_dir / "view";
  vo.view.title = "proca demo: the maps and the localized queries";
  vo.view.thumbnail_width = 256;
  for (int n : slices_) {
    ViewSlice s{Dir("maps") / ("slice" + std::to_string(n)), n, {}};
    for (const auto& [id, label] : std::vector<std::pair<std::string, std::string>>{
             {"proca-full", Label(kVariants[0])}, {"proca-all", Label(kVariants[3])}, {"densevlad", "DenseVLAD"}}) {
      for (const auto& [mode, suffix] : std::vector<std::pair<std::string, std::string>>{
               {"refine", " + refine"}, {"rig-sequence", ", rig + sequence"}}) {
        const fs::path poses = Dir("poses") / (id + "-" + mode + "-slice" + std::to_string(n) + ".txt");
        if (fs::is_regular_file(poses)) s.runs.push_back({label + suffix, poses});
      }
    }
    vo.slices.push_back(std::move(s));
  }
  const MapViewCounts c = proca::WriteView(vo);
  sections_.push_back({"3D view", "<p><a href=\"view/index.html\">The maps and the localized queries in 3D</a>: " +
                                      std::to_string(c.points) + " map points, " + std::to_string(c.cameras) +
                                      " reference cameras, " + std::to_string(c.queries) +
                                      " query poses, coloured by their error class (opens offline).</p>"});
}

// 8. Figures, the page, and the summary on stdout.
void Demo::WriteReport(std::chrono::steady_clock::time_point t_all) {
  const fs::path report_dir = Dir("report");
  FiguresOptions fo;
  fo.dataset = Dir("data");
  fo.slice = slices_.front();
  fo.model = Dir("runs") / "full";
  fo.model_all = Dir("runs") / "all";
  fo.log = Dir("poses") / ("proca-full-refine-slice" + std::to_string(slices_.front()) + ".txt.jsonl");
  fo.out = report_dir;
  fo.threads = options_.threads;
  const FiguresResult figures = WriteFigures(fo);

  std::vector<std::vector<std::string>> stage_rows;
  double total = 0;
  for (const auto& [g, s] : group_seconds_) {
    stage_rows.push_back({g, Fixed(s / 60, 1)});
    total += s;
  }
  stage_rows.push_back({"all stages", Fixed(total / 60, 1)});
  stage_rows.push_back({"this invocation", Fixed(Seconds(t_all) / 60, 1)});
  sections_.push_back({"Time per query", "<p>Median milliseconds per query, per slice (copy rows: the retrieval alone; " +
                                            [&] {
                                              std::string s;
                                              for (int n : slices_) s += (s.empty() ? "" : ", ") + std::to_string(n);
                                              return s;
                                            }() +
                                            ").</p>\n" + HtmlTable({"method", "ms per query"}, time_rows_)});
  sections_.push_back({"Stage costs", "<p>Minutes per stage group, as measured when each stage ran (a re-run reuses finished stages and keeps their times).</p>\n" +
                                         HtmlTable({"stage", "minutes"}, stage_rows)});
  WriteView(report_dir);
  const std::string intro = "The synthetic benchmark's " + options_.preset + " preset (seed " + std::to_string(options_.seed) +
                            (TrainSeed() != options_.seed ? ", trainings' seed " + std::to_string(TrainSeed()) : "") +
                            "), every " + std::to_string(options_.query_stride) +
                            " query. The paper's method is PROCA (and its ablations PROCA-A and PROCA-O), here "
                            "trained with this project's contrastive place term beside the paper's losses; "
                            "\"All codes + place term\" is the paper's All-codes baseline (the place encoder "
                            "without disentanglement) with that term. Both trained " +
                            std::to_string(options_.iters) + " iterations" +
                            (options_.ablations ? ", PROCA-A and PROCA-O " + std::to_string(options_.ablation_iters) : "") +
                            ", profile cpu, coded at " +
                            (options_.proca_input > 0 ? std::to_string(options_.proca_input) + " px"
                                                      : "index's default size") +
                            (options_.recolour_member > 0
                                 ? ", the All-codes code (the pair) with that of a second run trained with --place-recolour " +
                                       Fixed(options_.recolour_member, 2)
                                 : std::string()) +
                            ", top " + std::to_string(kDemoRerank) +
                            " re-ranked by aligned place maps. Refine: retrieval top-10, 2D-3D matching, RANSAC PnP, "
                            "refinement; copy: "
                            "the pose of the best reference image of the query's camera (the paper's protocol); "
                            "rig + sequence: refine with each query's candidates near where the traversal's earlier "
                            "queries put the vehicle, and a frame's two cameras together where one fails alone "
                            "(localize --sequence --rig).";
  WriteHtmlReport(report_dir / "index.html", "proca demo", intro, report_dir / "tables.json", sections_,
                  figures.figures);
  WriteStageLog();

  // The summary on stdout.
  io_.out << "\nTime per query (median ms, per slice):\n";
  for (const auto& r : time_rows_) io_.out << "  " << r[0] << ": " << r[1] << '\n';
  io_.out << "Stage costs (minutes):\n";
  for (const auto& r : stage_rows) io_.out << "  " << r[0] << ": " << r[1] << '\n';
  io_.out << "Similarity diagonal top-1: " << figures.diagonal_top1 << '\n';
  if (!figures.translation_check.empty()) {
    io_.out << "PROCA translations (training images): " << figures.translation_check << '\n';
  }
  io_.out << "Report: " << (report_dir / "index.html").string() << '\n';
}

}  // namespace

void AddDemoCommand(CLI::App& app, CommandAction* run) {
  auto options = std::make_shared<DemoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "demo", "Run the whole pipeline on the synthetic benchmark: tables, timings, figures and index.html");
  Writes(cmd->add_option("--out", options->out, "Demo folder (a re-run reuses its finished stages)"))->capture_default_str();
  cmd->add_option("--preset", options->preset, "Synthetic preset")
      ->check(CLI::IsMember(SynthPresetNames()))
      ->capture_default_str();
  cmd->add_option("--seed", options->seed, "Seed of the world and the training")->check(AtLeast(0))->capture_default_str();
  cmd->add_option("--train-seed", options->train_seed,
                  "Seed of the trainings alone (default: --seed): another draw of the same world's models, to "
                  "measure their spread")
      ->check(AtLeast(0));
  cmd->add_option("--iters", options->iters, "Training iterations of PROCA and All codes + place term")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_flag("--ablations", options->ablations, "Also train, index and localize PROCA-A and PROCA-O");
  cmd->add_option("--ablation-iters", options->ablation_iters, "Training iterations of PROCA-A and PROCA-O")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_option("--lr", options->lr, "Training learning rate")->capture_default_str()->check(Above(0));
  cmd->add_option("--place-lr", options->place_lr, "Training learning rate of D_p")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_option("--query-stride", options->query_stride, "Localize and score every Nth query of each slice")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_option("--colmap-slice", options->colmap_slice, "Slice for the COLMAP peer: first, a number, or none")
      ->capture_default_str();
  cmd->add_option("--colmap-retrieved", options->colmap_retrieved, "COLMAP peer: reference images matched per query")->check(AtLeast(1))
      ->capture_default_str();
  cmd->add_option("--colmap-words", options->colmap_words, "COLMAP peer: vocabulary tree size")->check(AtLeast(256))->capture_default_str();
  cmd->add_option("--colmap-vocabulary-images", options->colmap_vocabulary_images,
                  "COLMAP peer: reference images the tree is trained on (-1: all)")
      ->capture_default_str()
      ->check(AllOrAtLeast(1));
  cmd->add_option("--sequential-overlap", options->sequential_overlap, "Maps: COLMAP sequential matching overlap")->check(AtLeast(1))
      ->capture_default_str();
  cmd->add_option("--proca-input", options->proca_input,
                  "PROCA indexes: side of the square images are coded at, a multiple of 4 (0: proca index's default)")
      ->capture_default_str()
      ->check(CLI::Range(0, 4096));
  cmd->add_option("--recolour-member", options->recolour_member,
                  "All codes + place term: also train a run with --place-recolour S and concatenate its codes with the first run's "
                  "(0: the first run alone)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--threads", options->threads, "Threads of every stage")->capture_default_str()->check(AtLeast(1));
  cmd->callback([run, options] { *run = [options](const CommandIo& io) { return Demo(*options, io).Run(); }; });
}

}  // namespace proca
