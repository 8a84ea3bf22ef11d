// proca figures: the report's PNGs for a trained run on a CMU-layout slice —
// similarity matrices of place, appearance and occlusion codes (and of the
// "all" run's codes) over a sequence of places, query / retrieved pairs from
// a localize log, and the run's translation grids. figures.json lists them
// with captions for `proca eval --html`.
#include <algorithm>
#include <fstream>
#include <map>
#include <memory>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "core/input_error.h"
#include "core/text_io.h"
#include "dataset/cmu_conditions.h"
#include "dataset/cmu_dataset.h"
#include "eval/benchmark_tables.h"
#include "eval/figure_images.h"
#include "geometry/pose_error.h"
#include "learning/place_encoder.h"
#include "learning/proca_training.h"
#include "learning/translation_check.h"
#include "pipeline/commands.h"
#include "pipeline/figures.h"
#include "pipeline/localize_log.h"
#include "pipeline/option_checks.h"
#include "pipeline/path_options.h"

namespace proca {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Place {
  std::string query, reference;  // image names
  fs::path query_image, reference_image;
};

// `count` queries of one condition and camera spread along the slice, each
// with the reference image of the same camera nearest to its true position.
std::vector<Place> PlaceSequence(const CmuDataset& ds, int slice, const std::string& condition,
                                 const std::string& camera, int count) {
  std::vector<NamedPose> refs;
  for (const NamedPose& r : ds.DatabasePoses(slice)) {
    if (CameraIdOfImage(r.name) == camera) refs.push_back(r);
  }
  std::vector<NamedPose> queries;
  for (const NamedPose& q : ds.QueryPoses(slice)) {
    const std::optional<Condition> c = ConditionOfImage(q.name);
    if (c && c->WeatherColumn() == condition && CameraIdOfImage(q.name) == camera) queries.push_back(q);
  }
  if (refs.empty() || queries.empty()) {
    throw InputError("figures: slice " + std::to_string(slice) + " has no " + condition + " queries of camera " +
                     camera + " with ground truth, or no reference images of it");
  }
  std::sort(queries.begin(), queries.end(), [](const NamedPose& a, const NamedPose& b) { return a.name < b.name; });
  const CmuSlice& s = ds.Slice(slice);
  std::vector<Place> out;
  const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(count), queries.size());
  for (std::size_t i = 0; i < n; ++i) {
    const NamedPose& q = queries[i * queries.size() / n];
    const auto nearest = std::min_element(refs.begin(), refs.end(), [&](const NamedPose& a, const NamedPose& b) {
      return (a.pose.Center() - q.pose.Center()).norm() < (b.pose.Center() - q.pose.Center()).norm();
    });
    out.push_back({q.name, nearest->name, s.QueryDir() / q.name, s.DatabaseDir() / nearest->name});
  }
  return out;
}

int AppearanceIndex(const ProcaModelSpec& spec, char domain) {
  const auto it = std::find(spec.appearances.begin(), spec.appearances.end(), std::string(1, domain));
  return it == spec.appearances.end() ? -1 : static_cast<int>(it - spec.appearances.begin());
}

std::string Percent(double v) { return std::to_string(static_cast<int>(100 * v + 0.5)) + " %"; }

// Similarity matrices of the codes over a sequence of places (queries of
// one condition and camera against their nearest reference images); returns
// each panel's diagonal top-1 share.
json SimilarityFigure(const FiguresOptions& options, const CmuDataset& ds, int slice, const PlaceEncoder& enc,
                      FiguresResult* result) {
  const std::vector<Place> places = PlaceSequence(ds, slice, options.condition, options.camera, options.places);
  std::vector<fs::path> qpaths, rpaths;
  for (const Place& p : places) {
    qpaths.push_back(p.query_image);
    rpaths.push_back(p.reference_image);
  }
  const char query_domain = ConditionOfImage(places.front().query)->domain;
  std::vector<SimilarityPanel> panels;
  auto encode = [&](const PlaceEncoder& encoder, const std::string& title, const std::string& kind) {
    std::vector<RgbImage> qi, ri;
    const auto prepare = [&](const fs::path& p) { return kind == "place" ? encoder.PreparePlace(p) : encoder.Prepare(p); };
    for (const fs::path& p : qpaths) qi.push_back(prepare(p));
    for (const fs::path& p : rpaths) ri.push_back(prepare(p));
    SimilarityPanel panel{title, {}, {}};
    if (kind == "place") {
      panel.rows = encoder.Encode(qi);
      panel.columns = encoder.Encode(ri);
    } else if (kind == "appearance") {
      const int qd = AppearanceIndex(encoder.Spec(), query_domain), rd = AppearanceIndex(encoder.Spec(), 'A');
      if (qd < 0 || rd < 0) return;  // a run trained on other domains
      panel.rows = encoder.EncodeAppearance(qi, qd);
      panel.columns = encoder.EncodeAppearance(ri, rd);
    } else {
      panel.rows = encoder.EncodeOcclusion(qi);
      panel.columns = encoder.EncodeOcclusion(ri);
    }
    if (panel.rows.empty() || panel.rows.front().empty()) return;  // the variant has no such encoder
    panels.push_back(std::move(panel));
  };
  if (!options.model_all.empty()) {
    encode(*PlaceEncoder::Load(options.model_all, options.threads), "(a) all codes (no disentangling)", "place");
  }
  encode(enc, "(b) appearance codes", "appearance");
  encode(enc, "(c) occlusion codes", "occlusion");
  encode(enc, "(d) place codes", "place");
  WriteSimilarityFigure(panels, options.out / "similarity.png");
  std::string caption = "Similarity matrices: " + std::to_string(places.size()) + " " + options.condition +
                        " queries of camera " + options.camera + " along slice " + std::to_string(slice) +
                        " (rows) against the nearest reference image (columns); the ideal is a bright diagonal. "
                        "Row's best column on the diagonal:";
  json diag;
  for (const SimilarityPanel& p : panels) {
    const double d = DiagonalTop1(p);
    caption += " " + p.title.substr(4) + " " + Percent(d) + ";";
    diag[p.title] = d;
  }
  result->figures.push_back({"similarity.png", caption});
  result->diagonal_top1 = diag.dump();
  return diag;
}

// Query / retrieved pairs, one per condition, from a localize log.
void PairsFigure(const FiguresOptions& options, const CmuDataset& ds, int slice, FiguresResult* result) {
  std::map<std::string, Pose> truth;
  for (const NamedPose& p : ds.QueryPoses(slice)) truth.emplace(p.name, p.pose);
  std::map<std::string, Pose> refs;
  for (const NamedPose& p : ds.DatabasePoses(slice)) refs.emplace(p.name, p.pose);
  std::map<std::string, ImagePairExample> by_condition;
  for (const LoggedRetrieval& r : ReadLoggedRetrievals(options.log)) {
    const std::string& name = r.query;
    const std::string top = r.candidates.empty() ? "" : r.candidates.front();
    const std::optional<Condition> c = ConditionOfImage(name);
    if (!c || by_condition.count(c->WeatherColumn()) || !truth.count(name)) continue;
    if (top.empty() || !refs.count(top)) continue;
    const PoseError e = ComputePoseError(refs.at(top), truth.at(name));
    const bool correct = e.position_m <= 5 && e.rotation_deg <= 30;
    char cap[160];
    std::snprintf(cap, sizeof cap, "%s: top-1 %.1f m, %.0f deg away\n%s", c->WeatherColumn().c_str(), e.position_m,
                  e.rotation_deg, name.c_str());
    by_condition[c->WeatherColumn()] = {ds.Slice(slice).QueryDir() / name, ds.Slice(slice).DatabaseDir() / top,
                                        cap, correct};
  }
  std::vector<ImagePairExample> pairs;
  for (const std::string& col : ConditionColumns()) {
    if (by_condition.count(col)) pairs.push_back(by_condition.at(col));
  }
  if (!pairs.empty()) {
    WritePairFigure(pairs, options.out / "pairs.png");
    result->figures.push_back({"pairs.png",
                               "Query (left) and its top-1 retrieved reference image (right), one per "
                               "condition, from " +
                                   options.log.filename().string() +
                                   "; green: within 5 m and 30 deg of the query, red: not."});
  }
}

// PROCA translations: the run's newest training grids.
void TranslationGridsFigure(const FiguresOptions& options, FiguresResult* result) {
  std::vector<fs::path> grids;
  const fs::path grid_dir =
      (fs::is_directory(options.model) ? options.model : options.model.parent_path().parent_path()) / "grids";
  if (fs::is_directory(grid_dir)) {
    for (const auto& e : fs::directory_iterator(grid_dir)) {
      const std::string n = e.path().filename().string();
      if (e.path().extension() == ".png" && n.find(".partial") == std::string::npos) grids.push_back(e.path());
    }
  }
  // iter-N names sort by iteration when N has the same width; sort by number.
  auto iteration = [](const fs::path& p) {
    const std::string s = p.stem().string();
    const auto dash = s.rfind('-');
    return dash == std::string::npos ? 0L : std::atol(s.c_str() + dash + 1);
  };
  std::sort(grids.begin(), grids.end(), [&](const fs::path& a, const fs::path& b) { return iteration(a) < iteration(b); });
  if (grids.size() > 4) grids.erase(grids.begin(), grids.end() - 4);
  if (!grids.empty()) {
    WriteCaptionedStrips(
        grids,
        {"x", "y", "y in x's domain", "x in y's domain", "x cycle", "y cycle", "x self", "y self", "x->y rot. back"},
        options.out / "translations.png");
    result->figures.push_back({"translations.png", "PROCA translations during training (newest " +
                                                      std::to_string(grids.size()) + " grids of the run, iterations " +
                                                      std::to_string(iteration(grids.front())) + " to " +
                                                      std::to_string(iteration(grids.back())) + ")."});
  }
}

// The translation check on the run's training images.
json TranslationCheckFigure(const FiguresOptions& options, const PlaceEncoder& enc, FiguresResult* result) {
  const fs::path training =
      !options.training.empty()
          ? options.training
          : (fs::is_directory(options.dataset / "training") ? options.dataset / "training" : fs::path());
  json check_json;
  if (training.empty() || !enc.Spec().parts.translation) return check_json;
  TranslationCheckOptions tc;
  tc.data = training;
  tc.sheet = options.out / "translation-check.png";
  const TranslationCheck c = CheckTranslations(enc, tc);
  char cap[640];
  std::snprintf(cap, sizeof cap,
                "Translations of %d training pairs (rows: x | y | x in y's appearance | x reconstructed; the "
                "first 8). A colour classifier of the appearance domain names the target domain for %s of the "
                "translations (untranslated inputs: %s, real images: %s, chance %s); the translation's best "
                "gradient-structure match among all %d inputs is its own source for %s (self-reconstructions: "
                "%s). The images are the run's training data, not held out (proca translate --frames checks "
                "held-out frames).",
                c.pairs, Percent(c.translated.weather).c_str(), Percent(c.weather_of_inputs).c_str(),
                Percent(c.weather_of_real).c_str(), Percent(1.0 / c.domains).c_str(), 2 * c.pairs,
                Percent(c.translated.scene).c_str(), Percent(c.reconstructed.scene).c_str());
  result->figures.push_back({"translation-check.png", cap});
  result->translation_check = "weather " + Percent(c.translated.weather) + " (untranslated " +
                             Percent(c.weather_of_inputs) + ", real " + Percent(c.weather_of_real) + "), scene " +
                             Percent(c.translated.scene) + " (self-reconstructions " +
                             Percent(c.reconstructed.scene) + ")";
  check_json = {{"pairs", c.pairs},
                {"weather_translated", c.translated.weather},
                {"weather_of_inputs", c.weather_of_inputs},
                {"weather_of_real", c.weather_of_real},
                {"scene_translated", c.translated.scene},
                {"scene_reconstructed", c.reconstructed.scene}};
  return check_json;
}

}  // namespace

FiguresResult WriteFigures(const FiguresOptions& options) {
  if (options.model.empty()) throw InputError("figures: give --model RUN");
  const CmuDataset ds = CmuDataset::Open(options.dataset);
  const int slice = options.slice >= 0 ? options.slice : ds.SliceNumbers().front();
  const std::unique_ptr<PlaceEncoder> enc = PlaceEncoder::Load(options.model, options.threads);
  const bool created = !fs::exists(options.out);
  fs::create_directories(options.out);
  FiguresResult result;
  // The figures are one output: a failure removes those this run wrote
  // (each file is written whole), so no figure list mixes two runs.
  try {
    const json diag = SimilarityFigure(options, ds, slice, *enc, &result);
    if (!options.log.empty()) PairsFigure(options, ds, slice, &result);
    TranslationGridsFigure(options, &result);
    const json check_json = TranslationCheckFigure(options, *enc, &result);

    json list = json::array();
    for (const HtmlFigure& f : result.figures) list.push_back({{"file", f.file}, {"caption", f.caption}});
    WriteFileAtomically(
        options.out / "figures.json",
        json{{"figures", list}, {"similarity_diagonal_top1", diag}, {"translation_check", check_json}}.dump(2) +
            "\n");
  } catch (...) {
    std::error_code ec;
    for (const HtmlFigure& f : result.figures) fs::remove(options.out / f.file, ec);
    if (created) fs::remove(options.out, ec);  // only if empty
    throw;
  }
  return result;
}

std::vector<HtmlFigure> ReadFigureList(const fs::path& dir) {
  const fs::path file = dir / "figures.json";
  std::ifstream in(file);
  if (!in) throw InputError::InFile(file.string(), "cannot read the figure list (run proca figures)");
  const json j = json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("figures")) throw InputError::InFile(file.string(), "is not a figure list");
  std::vector<HtmlFigure> out;
  for (const json& f : j["figures"]) out.push_back({f.value("file", ""), f.value("caption", "")});
  return out;
}

void AddFiguresCommand(CLI::App& app, CommandAction* run) {
  auto options = std::make_shared<FiguresOptions>();
  CLI::App* cmd = app.add_subcommand(
      "figures", "Report figures: code similarity matrices, query/retrieved pairs, PROCA translations");
  Reads(cmd->add_option("--dataset", options->dataset, "CMU-Seasons layout with ground truth"))->required();
  cmd->add_option("--slice", options->slice, "Slice (default: the first)");
  Reads(cmd->add_option("--model", options->model,
                  "PROCA run (or checkpoint): appearance, occlusion and place codes"))->required();
  Reads(cmd->add_option("--model-all", options->model_all, "The \"all\" variant's run: its codes as panel (a)"));
  cmd->add_option("--condition", options->condition, "Query condition of the sequence (Table I column)")
      ->capture_default_str()
      ->check(CLI::IsMember({"Overcast", "Sunny", "Low Sun", "Cloudy", "Snow"}));
  cmd->add_option("--camera", options->camera, "Camera of the sequence")->capture_default_str();
  cmd->add_option("--places", options->places, "Places in the sequence")->capture_default_str()->check(Within(2, 200));
  Reads(cmd->add_option("--log", options->log, "A proca localize JSONL log: one query / top-1 pair per condition"));
  cmd->add_option("--threads", options->threads, "Encoding threads")->capture_default_str()->check(AtLeast(1));
  Reads(cmd->add_option("--training", options->training,
                  "The run's training data, for translation-check.png (default: DATASET/training if present)"));
  Writes(cmd->add_option("--out", options->out, "Folder for the PNGs and figures.json"))->required();
  cmd->callback([run, options] {
    *run = [options](const CommandIo& io) {
      const FiguresResult r = WriteFigures(*options);
      for (const HtmlFigure& f : r.figures) io.out << (options->out / f.file).string() << '\n';
      spdlog::info("figures: similarity diagonal top-1 {}", r.diagonal_top1);
      return 0;
    };
  });
}

}  // namespace proca
