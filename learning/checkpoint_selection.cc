#include "learning/checkpoint_selection.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "core/input_error.h"
#include "core/json_fields.h"
#include "core/text_io.h"
#include "learning/proca_training.h"

namespace proca {

namespace fs = std::filesystem;

namespace {

// Each image's position along the route: its frame for aligned frames,
// else its centre's coordinate along the centres' principal direction (the
// training section is one drive, so this orders it).
std::vector<std::vector<double>> RoutePositions(const TrainingSet& set) {
  std::vector<std::vector<double>> t(set.places.size());
  bool posed = false;
  double mean[3] = {0, 0, 0};
  std::size_t n = 0;
  for (const auto& domain : set.places) {
    for (const PlaceLabel& l : domain) {
      if (!l.posed) continue;
      posed = true;
      for (int k = 0; k < 3; ++k) mean[k] += l.centre[k];
      ++n;
    }
  }
  Eigen::Vector3d dir = Eigen::Vector3d::UnitX();
  if (posed) {
    for (double& m : mean) m /= static_cast<double>(n);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& domain : set.places) {
      for (const PlaceLabel& l : domain) {
        const Eigen::Vector3d c(l.centre[0] - mean[0], l.centre[1] - mean[1], l.centre[2] - mean[2]);
        cov += c * c.transpose();
      }
    }
    // Eigenvalues come in increasing order: the last vector is the route's.
    dir = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(2);
    // One sign for one route: its largest component positive.
    Eigen::Index big = 0;
    dir.cwiseAbs().maxCoeff(&big);
    if (dir[big] < 0) dir = -dir;
  }
  for (std::size_t d = 0; d < set.places.size(); ++d) {
    for (const PlaceLabel& l : set.places[d]) {
      if (l.posed) {
        double s = 0;
        for (int k = 0; k < 3; ++k) s += (l.centre[k] - mean[k]) * dir[k];
        t[d].push_back(s);
      } else {
        t[d].push_back(l.frame);
      }
    }
  }
  return t;
}

bool HasPositive(const HeldOutImage& q, const std::vector<HeldOutImage>& images, const PlaceRule& rule) {
  for (const HeldOutImage& r : images) {
    if (r.appearance == 0 && PlaceRelation(q.label, r.label, rule) == 1) return true;
  }
  return false;
}

}  // namespace

HeldOutSet HoldOutForSelection(TrainingSet* set, double share, const PlaceRule& rule) {
  if (!(share > 0 && share <= 0.5)) {
    throw InputError("--select-on must be above 0 and at most 0.5 (the share of the training route held out), got " +
                     std::to_string(share));
  }
  if (set->places.empty()) {
    throw InputError(set->root.string() +
                     ": --select-on scores place recall on held-out images and needs place labels (poses or "
                     "--aligned-frames)");
  }
  const std::vector<std::vector<double>> t = RoutePositions(*set);
  std::vector<double> all;
  for (const auto& d : t) all.insert(all.end(), d.begin(), d.end());
  std::sort(all.begin(), all.end());
  const std::size_t cut = std::min(all.size() - 1, static_cast<std::size_t>(std::floor(all.size() * (1 - share))));
  const double threshold = all[cut];
  const bool posed = set->places.front().front().posed;
  const double margin = posed ? 2 * rule.max_distance_m : 2.0 * rule.frames;

  HeldOutSet out;
  for (std::size_t d = 0; d < set->images.size(); ++d) {
    std::vector<fs::path> kept_images;
    std::vector<PlaceLabel> kept_places;
    for (std::size_t i = 0; i < set->images[d].size(); ++i) {
      if (t[d][i] >= threshold) {
        out.images.push_back({set->images[d][i], set->domains[d].appearance, set->places[d][i]});
      } else if (t[d][i] < threshold - margin) {
        kept_images.push_back(set->images[d][i]);
        kept_places.push_back(set->places[d][i]);
      } else {
        ++out.dropped;
      }
    }
    if (kept_images.empty()) {
      throw InputError(set->root.string() + ": --select-on " + std::to_string(share) + " leaves the domain " +
                       set->domains[d].folder + " no training image; lower it");
    }
    set->images[d] = std::move(kept_images);
    set->places[d] = std::move(kept_places);
  }
  for (const HeldOutImage& im : out.images) {
    const bool query = im.appearance != 0 && HasPositive(im, out.images, rule);
    out.is_query.push_back(query);
    if (im.appearance == 0) ++out.references;
    if (query) ++out.queries;
  }
  if (out.references == 0 || out.queries == 0) {
    throw InputError(set->root.string() + ": the held-out stretch of --select-on " + std::to_string(share) +
                     " has no query with a same-place image of the first appearance (" + set->appearances.at(0) +
                     "); raise it");
  }
  return out;
}

double HeldOutRecallAt1(const HeldOutSet& held_out, const std::vector<std::vector<float>>& codes,
                        const PlaceRule& rule) {
  const std::vector<HeldOutImage>& images = held_out.images;
  if (codes.size() != images.size() || held_out.is_query.size() != images.size()) {
    throw InputError("HeldOutRecallAt1: one code per held-out image");
  }
  std::size_t queries = 0, hits = 0;
  for (std::size_t q = 0; q < images.size(); ++q) {
    if (!held_out.is_query[q]) continue;
    ++queries;
    double best = -HUGE_VAL;
    std::size_t top = 0;
    for (std::size_t r = 0; r < images.size(); ++r) {
      if (images[r].appearance != 0) continue;
      double dot = 0;
      for (std::size_t k = 0; k < codes[q].size(); ++k) dot += static_cast<double>(codes[q][k]) * codes[r][k];
      if (dot > best) {
        best = dot;
        top = r;
      }
    }
    if (PlaceRelation(images[q].label, images[top].label, rule) == 1) ++hits;
  }
  return queries == 0 ? 0 : 100.0 * static_cast<double>(hits) / static_cast<double>(queries);
}

fs::path SelectionFile(const fs::path& run) { return run / "selection.json"; }

std::optional<SelectionRecord> ReadSelectionRecord(const fs::path& run) {
  const fs::path file = SelectionFile(run);
  if (!fs::is_regular_file(file)) return std::nullopt;
  SelectionRecord r;
  try {
    const nlohmann::json j = nlohmann::json::parse(ReadWholeFile(file));
    r.share = j.at("share").get<double>();
    for (const nlohmann::json& s : j.at("scores")) {
      r.scores.emplace_back(JsonInt(s.at("iteration")), s.at("recall_at_1").get<double>());
    }
    r.checkpoint = j.at("checkpoint").get<std::string>();
    r.iteration = JsonInt(j.at("iteration"));
    r.recall = j.at("recall_at_1").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError::InFile(file.string(), std::string("is not a selection record (") + e.what() + ")");
  }
  // A bare file name: the record cannot point outside the run.
  if (!r.checkpoint.empty()) {
    if (fs::path(r.checkpoint).filename() != fs::path(r.checkpoint)) {
      throw InputError::InFile(file.string(), "names a checkpoint outside checkpoints/: " + r.checkpoint);
    }
    if (!fs::is_regular_file(run / "checkpoints" / r.checkpoint)) {
      throw InputError::InFile(file.string(),
                               "names the selected checkpoint " + r.checkpoint + ", which is not there");
    }
  }
  return r;
}

void WriteSelectionRecord(const fs::path& run, const SelectionRecord& r, const HeldOutSet& held_out,
                          const PlaceRule& rule) {
  nlohmann::json scores = nlohmann::json::array();
  for (const auto& [it, recall] : r.scores) scores.push_back({{"iteration", it}, {"recall_at_1", recall}});
  const nlohmann::json j = {
      {"share", r.share},
      {"held_out",
       {{"images", held_out.images.size()},
        {"references", held_out.references},
        {"queries", held_out.queries},
        {"dropped", held_out.dropped}}},
      {"rule", {{"max_distance_m", rule.max_distance_m}, {"max_angle_deg", rule.max_angle_deg}, {"frames", rule.frames}}},
      {"scores", scores},
      {"checkpoint", r.checkpoint},
      {"iteration", r.iteration},
      {"recall_at_1", r.recall}};
  WriteFileAtomically(SelectionFile(run), j.dump(1) + "\n");
}

fs::path ModelCheckpoint(const fs::path& run) {
  const std::optional<SelectionRecord> record = ReadSelectionRecord(run);
  if (record && !record->checkpoint.empty()) return run / "checkpoints" / record->checkpoint;
  const std::vector<fs::path> all = Checkpoints(run);
  return all.empty() ? fs::path() : all.back();
}

}  // namespace proca
