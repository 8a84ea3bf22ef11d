#include "learning/checkpoint_selection.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/input_error.h"
#include "core/json_fields.h"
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
  double dir[3] = {1, 0, 0};
  if (posed) {
    for (double& m : mean) m /= static_cast<double>(n);
    double cov[3][3] = {};
    for (const auto& domain : set.places) {
      for (const PlaceLabel& l : domain) {
        for (int a = 0; a < 3; ++a) {
          for (int b = 0; b < 3; ++b) cov[a][b] += (l.centre[a] - mean[a]) * (l.centre[b] - mean[b]);
        }
      }
    }
    // Power iteration from each axis; the largest variance wins.
    double best = -1;
    for (int start = 0; start < 3; ++start) {
      double v[3] = {0, 0, 0};
      v[start] = 1;
      for (int it = 0; it < 100; ++it) {
        double w[3] = {0, 0, 0};
        for (int a = 0; a < 3; ++a) {
          for (int b = 0; b < 3; ++b) w[a] += cov[a][b] * v[b];
        }
        const double norm = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
        if (norm == 0) break;
        for (int a = 0; a < 3; ++a) v[a] = w[a] / norm;
      }
      double variance = 0;
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) variance += v[a] * cov[a][b] * v[b];
      }
      if (variance > best) {
        best = variance;
        std::copy(v, v + 3, dir);
      }
    }
    // One sign for one route, whichever start found it.
    const int big = static_cast<int>(std::max_element(dir, dir + 3, [](double a, double b) {
                                       return std::abs(a) < std::abs(b);
                                     }) - dir);
    if (dir[big] < 0) {
      for (double& d : dir) d = -d;
    }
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
    if (im.appearance == 0) {
      ++out.references;
    } else if (HasPositive(im, out.images, rule)) {
      ++out.queries;
    }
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
  if (codes.size() != images.size()) throw InputError("HeldOutRecallAt1: one code per held-out image");
  std::size_t queries = 0, hits = 0;
  for (std::size_t q = 0; q < images.size(); ++q) {
    if (images[q].appearance == 0 || !HasPositive(images[q], images, rule)) continue;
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

fs::path ModelCheckpoint(const fs::path& run) {
  const fs::path file = SelectionFile(run);
  if (fs::is_regular_file(file)) {
    std::ifstream in(file);
    std::string name;
    try {
      const nlohmann::json j = nlohmann::json::parse(in);
      name = j.at("checkpoint").get<std::string>();
    } catch (const nlohmann::json::exception& e) {
      throw InputError::InFile(file.string(), std::string("is not a selection record (") + e.what() + ")");
    }
    // A bare file name: the record cannot point outside the run.
    if (!name.empty()) {
      if (fs::path(name).filename() != fs::path(name)) {
        throw InputError::InFile(file.string(), "names a checkpoint outside checkpoints/: " + name);
      }
      const fs::path path = run / "checkpoints" / name;
      if (!fs::is_regular_file(path)) {
        throw InputError::InFile(file.string(), "names the selected checkpoint " + name + ", which is not there");
      }
      return path;
    }
  }
  const std::vector<fs::path> all = Checkpoints(run);
  return all.empty() ? fs::path() : all.back();
}

}  // namespace proca
