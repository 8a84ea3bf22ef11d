#include "learning/place_labels.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/input_error.h"
#include "dataset/cmu_dataset.h"
#include "dataset/pose_list_io.h"

namespace proca {

namespace fs = std::filesystem;

namespace {

// The pair's distance and angle in units of the rule (u, v); false when the
// two labels cannot be compared. Aligned frames have no angle (v = 0); a
// rule of 0 frames makes any gap infinitely far.
bool RuleUnits(const PlaceLabel& a, const PlaceLabel& b, const PlaceRule& rule, double* u, double* v) {
  if (a.posed && b.posed) {
    double d2 = 0, dot = 0;
    for (int k = 0; k < 3; ++k) {
      d2 += (a.centre[k] - b.centre[k]) * (a.centre[k] - b.centre[k]);
      dot += a.axis[k] * b.axis[k];
    }
    *u = std::sqrt(d2) / rule.max_distance_m;
    *v = std::acos(std::clamp(dot, -1.0, 1.0)) * 180.0 / M_PI / rule.max_angle_deg;
    return true;
  }
  if (a.frame >= 0 && b.frame >= 0) {
    const int gap = std::abs(a.frame - b.frame);
    *u = gap == 0 ? 0 : rule.frames > 0 ? static_cast<double>(gap) / rule.frames : HUGE_VAL;
    *v = 0;
    return true;
  }
  return false;
}

}  // namespace

int PlaceRelation(const PlaceLabel& a, const PlaceLabel& b, const PlaceRule& rule) {
  double u = 0, v = 0;
  if (!RuleUnits(a, b, rule, &u, &v)) return 0;
  if (u <= 1 && v <= 1) return 1;
  return u > 2 || v > 2 ? -1 : 0;
}

double PlaceTarget(const PlaceLabel& a, const PlaceLabel& b, const PlaceRule& rule) {
  double u = 0, v = 0;
  if (rule.grading <= 0 || !RuleUnits(a, b, rule, &u, &v) || u > 2 || v > 2) return 0;
  return std::exp(-(u * u + v * v) / (2 * rule.grading * rule.grading));
}

namespace {

// The rule's distance and frames `scale` times wider (the angle as it is).
PlaceRule Widened(const PlaceRule& rule, double scale) {
  PlaceRule wide = rule;
  wide.max_distance_m *= scale;
  wide.frames = static_cast<int>(std::lround(rule.frames * scale));
  return wide;
}

}  // namespace

bool IsHardNegative(const PlaceLabel& a, const PlaceLabel& b, const PlaceRule& rule, double scale) {
  if (PlaceRelation(a, b, rule) != -1) return false;
  return PlaceRelation(a, b, Widened(rule, scale)) == 1;
}

void LoadPlaceLabels(const PlaceLabelOptions& options, TrainingSet* set) {
  set->places.clear();
  set->place_source.clear();
  if (!options.enabled) return;
  fs::path poses = options.poses;
  if (poses.empty() && options.aligned_frames < 0 && fs::is_regular_file(set->root / kTrainingPosesFile)) {
    poses = set->root / kTrainingPosesFile;
  }
  if (!poses.empty() && options.aligned_frames >= 0) {
    throw InputError("--aligned-frames and a pose file (" + poses.string() + ") are two place labellings; give one");
  }
  if (options.aligned_frames >= 0) {
    if (set->occlusion_labels) {
      throw InputError(set->root.string() +
                       ": --aligned-frames needs one folder per domain whose k-th images show one place; a label "
                       "file splits each appearance into clear and occluded folders, so give poses instead");
    }
    set->places.resize(set->images.size());
    for (std::size_t d = 0; d < set->images.size(); ++d) {
      for (std::size_t i = 0; i < set->images[d].size(); ++i) {
        PlaceLabel l;
        l.frame = set->first_position.at(d) + static_cast<int>(i);
        set->places[d].push_back(l);
      }
    }
    set->place_source = "aligned frames";
    return;
  }
  if (poses.empty()) return;
  std::map<std::string, Pose> by_name;
  for (const NamedPose& p : ReadCmuPoses(poses)) by_name.emplace(fs::path(p.name).filename().string(), p.pose);
  set->places.resize(set->images.size());
  for (std::size_t d = 0; d < set->images.size(); ++d) {
    for (const fs::path& image : set->images[d]) {
      const auto it = by_name.find(image.filename().string());
      if (it == by_name.end()) {
        throw InputError::InFile(poses.string(), "has no pose for the training image " + image.string());
      }
      PlaceLabel l;
      l.posed = true;
      const Eigen::Vector3d c = it->second.Center();
      const Eigen::Vector3d z = it->second.Rotation().row(2).transpose();
      for (int k = 0; k < 3; ++k) {
        l.centre[k] = c[k];
        l.axis[k] = z[k];
      }
      set->places[d].push_back(l);
    }
  }
  set->place_source = "poses " + poses.string();
}

PlaceSampler::PlaceSampler(const TrainingSet& set, int load_size, int crop_size, const PlaceRule& rule,
                           std::uint64_t seed, const PlaceMining& mining, const PlaceRecolour& recolour)
    : set_(set),
      rule_(rule),
      mining_(mining),
      recolour_(recolour),
      load_size_(load_size),
      crop_size_(crop_size),
      rng_(seed) {
  if (set.places.empty()) return;
  // Every same-place image of another domain, per image: O(n^2), a few
  // million label comparisons for the training sets at hand.
  std::vector<std::pair<int, int>> all;
  for (std::size_t d = 0; d < set.places.size(); ++d) {
    for (std::size_t i = 0; i < set.places[d].size(); ++i) all.emplace_back(static_cast<int>(d), static_cast<int>(i));
  }
  for (const auto& a : all) {
    std::vector<std::pair<int, int>> pos;
    for (const auto& b : all) {
      if (b.first == a.first) continue;
      if (PlaceRelation(set.places[a.first][a.second], set.places[b.first][b.second], rule_) == 1) pos.push_back(b);
    }
    if (pos.empty()) continue;
    anchors_.push_back(a);
    positives_.push_back(std::move(pos));
  }
  if (mining_.share <= 0) return;
  const PlaceRule wide = Widened(rule_, mining_.scale);
  hard_negatives_.resize(anchors_.size());
  for (std::size_t i = 0; i < anchors_.size(); ++i) {
    const PlaceLabel& a = set.places[anchors_[i].first][anchors_[i].second];
    for (std::size_t j = 0; j < anchors_.size(); ++j) {
      const PlaceLabel& b = set.places[anchors_[j].first][anchors_[j].second];
      const bool near = rule_.grading > 0 ? j != i && PlaceRelation(a, b, wide) == 1
                                          : IsHardNegative(a, b, rule_, mining_.scale);
      if (near) hard_negatives_[i].push_back(j);
    }
  }
}

TrainingSample PlaceSampler::Sample(int domain, int index) {
  TrainingSample s;
  s.domain = domain;
  s.index = index;
  std::uniform_int_distribution<int> offset(0, load_size_ - crop_size_);
  s.crop_x = offset(rng_);
  s.crop_y = offset(rng_);
  // Without recolouring no further draws, so that such runs sample as before.
  if (recolour_.share > 0 && std::uniform_real_distribution<double>(0, 1)(rng_) < recolour_.share) {
    std::uniform_real_distribution<float> unit(0, 1), colour(-1, 1), width(0.1f, 0.4f);
    s.recolour.on = true;
    s.recolour.seed_x = unit(rng_);
    s.recolour.seed_y = unit(rng_);
    for (float& c : s.recolour.colour) c = colour(rng_);
    s.recolour.width = width(rng_);
  }
  return s;
}

PlaceBatch PlaceSampler::Next(int places) {
  PlaceBatch b;
  if (anchors_.empty() || places < 1) return b;
  std::uniform_int_distribution<std::size_t> pick(0, anchors_.size() - 1);
  std::vector<std::size_t> drawn;
  for (int p = 0; p < places; ++p) {
    std::size_t a = pick(rng_);
    // Without mining no further draws, so that such runs sample as before.
    if (mining_.share > 0 && !drawn.empty() && std::uniform_real_distribution<double>(0, 1)(rng_) < mining_.share) {
      const auto& hard = hard_negatives_[drawn[std::uniform_int_distribution<std::size_t>(0, drawn.size() - 1)(rng_)]];
      if (!hard.empty()) a = hard[std::uniform_int_distribution<std::size_t>(0, hard.size() - 1)(rng_)];
    }
    drawn.push_back(a);
    const auto& pos = positives_[a];
    const auto& q = pos[std::uniform_int_distribution<std::size_t>(0, pos.size() - 1)(rng_)];
    b.samples.push_back(Sample(anchors_[a].first, anchors_[a].second));
    b.samples.push_back(Sample(q.first, q.second));
  }
  const std::size_t n = b.samples.size();
  b.relation.assign(n * n, 0);
  if (rule_.grading > 0) b.target.assign(n * n, 0.f);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      if (i == j) continue;
      const TrainingSample& x = b.samples[i];
      const TrainingSample& y = b.samples[j];
      const PlaceLabel& px = set_.places[x.domain][x.index];
      const PlaceLabel& py = set_.places[y.domain][y.index];
      b.relation[i * n + j] = static_cast<std::int8_t>(PlaceRelation(px, py, rule_));
      if (rule_.grading > 0) b.target[i * n + j] = static_cast<float>(PlaceTarget(px, py, rule_));
    }
  }
  return b;
}

std::string PlaceSampler::State() const {
  std::ostringstream s;
  s << rng_;
  return s.str();
}

void PlaceSampler::SetState(const std::string& state) {
  std::istringstream s(state);
  s >> rng_;
  if (!s) throw InputError("corrupt place sampler state in checkpoint");
}

}  // namespace proca
