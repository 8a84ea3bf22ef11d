#include "proca/localizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <mutex>
#include <set>
#include <utility>

#include <spdlog/spdlog.h>

#include "core/elapsed_time.h"
#include "core/enum_names.h"
#include "core/input_error.h"
#include "dataset/image_header.h"
#include "localization/map_candidates.h"
#include "localization/query_localizer.h"
#include "localization/rig_absolute_pose.h"
#include "mapping/point_cloud.h"

namespace proca {

namespace {

constexpr std::pair<QueryStatus, const char*> kStatusNames[] = {
    {QueryStatus::kRefined, "refined"}, {QueryStatus::kCopied, "copied"},       {QueryStatus::kFallback, "fallback"},
    {QueryStatus::kFailed, "failed"},   {QueryStatus::kPredicted, "predicted"}, {QueryStatus::kRig, "rig"},
};
constexpr std::pair<CandidatesFrom, const char*> kCandidatesFromNames[] = {
    {CandidatesFrom::kGlobal, "global"},
    {CandidatesFrom::kPrior, "prior"},
    {CandidatesFrom::kGlobalAfterPrior, "global after the prior"},
    {CandidatesFrom::kMotion, "motion"},
};

}  // namespace

std::string_view NameOf(QueryStatus status) { return NameIn(kStatusNames, status); }

std::optional<QueryStatus> QueryStatusNamed(const std::string& name) { return ValueNamed(kStatusNames, name); }

std::string_view NameOf(CandidatesFrom from) { return NameIn(kCandidatesFromNames, from); }

namespace {

// `camera` for an image of width x height (`what` names it in errors).
Camera CameraForSize(const std::string& what, int width, int height, const Camera& camera) {
  if (width == camera.width() && height == camera.height()) return camera;
  const double ax = static_cast<double>(width) / camera.width();
  const double ay = static_cast<double>(height) / camera.height();
  if (std::abs(ax - ay) > 1e-3 * ax) {
    throw InputError(what + ": image is " + std::to_string(width) + "x" + std::to_string(height) +
                     " but its camera is " + std::to_string(camera.width()) + "x" + std::to_string(camera.height()) +
                     " (another aspect ratio)");
  }
  return camera.Rescaled(width, height);
}

}  // namespace

Camera CameraForImage(const std::filesystem::path& image, const Camera& camera) {
  const ImageFileCheck check = CheckImageFile(image);
  const std::optional<ImageSize>& size = check.size;
  if (!size) throw InputError::InFile(image.string(), "cannot read the query image");
  if (!check.complete) throw InputError::InFile(image.string(), "query image is cut short (truncated)");
  return CameraForSize(image.string(), size->width, size->height, camera);
}

Camera CameraForQuery(const Query& query) {
  if (!query.pixels) return CameraForImage(query.image, query.camera);
  const std::string what = "query " + query.name;
  CheckColorImage(*query.pixels, what);
  return CameraForSize(what, query.pixels->width, query.pixels->height, query.camera);
}

namespace {

using Clock = std::chrono::steady_clock;

// Candidates on their way to a QueryResult: map image indices best first,
// the retrieval's scores of those that have one, and the re-ranking's
// measurements (empty when it aligned none).
struct Choice {
  std::vector<std::uint32_t> images;
  std::vector<float> scores;
  std::vector<std::optional<ViewShift>> shifts;
};

struct Attempt {
  std::optional<Pose> pose;
  QueryStatus status = QueryStatus::kFailed;
};

void AddSeconds(std::optional<double>* stage, double seconds) { *stage = stage->value_or(0.0) + seconds; }

std::vector<Candidate> CandidatesOf(const Choice& choice) {
  std::vector<Candidate> out;
  for (std::size_t i = 0; i < choice.images.size(); ++i) {
    Candidate c{choice.images[i], std::nullopt, std::nullopt};
    if (i < choice.scores.size()) c.score = choice.scores[i];
    if (i < choice.shifts.size()) c.shift = choice.shifts[i];
    out.push_back(c);
  }
  return out;
}

}  // namespace

struct Localizer::Impl {
  const ReferenceMap& map;
  const Retriever* retriever;
  const LocalizerConfig& config;
  std::map<std::string, std::uint32_t> image_of_name;
  // Built when first needed (priors, the rig): a k-d tree over the map.
  mutable std::once_flag spatial_once;
  mutable std::unique_ptr<MapSpatialIndex> spatial;

  Impl(const ReferenceMap& m, const Retriever* r, const LocalizerConfig& c) : map(m), retriever(r), config(c) {
    for (std::uint32_t i = 0; i < map.images.size(); ++i) image_of_name.emplace(map.images[i].name, i);
  }

  const MapSpatialIndex& Spatial() const {
    std::call_once(spatial_once, [this] { spatial = std::make_unique<MapSpatialIndex>(map); });
    return *spatial;
  }

  // Whether a reference camera lies within the prior's radius of the pose's
  // centre (PoseAgreesWithPrior says why).
  bool NearReference(const Pose& pose) const {
    return !Spatial().ImagesWithin(pose.Center(), config.prior.radius_m).empty();
  }

  // The ranking: the top k or, with `all`, every image the retrieval ranks
  // (a prior then picks among them). A query the index cannot encode gets
  // none, and its message.
  // `shift_columns` gets the re-ranking map of a query given as pixels
  // (a file's is kept by the descriptor, keyed by its path).
  std::vector<std::uint32_t> Ranked(const Query& q, bool all, std::vector<float>* scores, std::string* message,
                                    StageSeconds* seconds, std::vector<float>* shift_columns,
                                    std::vector<float>* code_out = nullptr) const {
    std::vector<std::uint32_t> candidates;
    const int k = all ? static_cast<int>(map.images.size()) : config.top_k;
    switch (config.retrieval) {
      case CandidateRetrieval::kIndex: {
        const auto tr = Clock::now();
        try {
          const bool rerank = config.rerank.k > 0;
          const std::vector<float> code =
              q.pixels ? retriever->Encode(*q.pixels, rerank ? shift_columns : nullptr) : retriever->Encode(q.image);
          for (const RetrievedImage& h : retriever->Search(code, k, config.same_camera ? q.camera_key : "")) {
            candidates.push_back(image_of_name.at(h.name));
            scores->push_back(h.score);
          }
          if (code_out != nullptr) *code_out = code;
        } catch (const InputError& e) {
          *message = e.what();  // the query fails later, with no candidates
        }
        seconds->retrieval = SecondsSince(tr);
        break;
      }
      case CandidateRetrieval::kOracle: {
        if (!q.truth) throw InputError("the oracle's candidates need the ground truth of query " + q.name);
        OracleOptions oracle;
        oracle.k = k;
        oracle.max_view_angle_deg = config.oracle_max_angle_deg;
        if (config.same_camera) {
          for (std::uint32_t c = 0; c < map.cameras.size(); ++c) {
            if (map.cameras[c].key == q.camera_key) oracle.camera = c;
          }
        }
        candidates = OracleCandidates(map, *q.truth, oracle);
        break;
      }
      case CandidateRetrieval::kExhaustive:
        for (std::uint32_t i = 0; i < map.images.size(); ++i) candidates.push_back(i);
        break;
      case CandidateRetrieval::kPairs:
        for (const std::string& name : q.candidates) {
          if (candidates.size() >= static_cast<std::size_t>(k)) break;
          const auto it = image_of_name.find(name);
          if (it == image_of_name.end()) {
            throw InputError("query " + q.name + ": candidate " + name + " is not an image of the map");
          }
          candidates.push_back(it->second);
        }
        break;
    }
    return candidates;
  }

  // The first top-k of the ranking, or with a prior the first top-k of
  // those whose camera centre lies in its circle (for an unranked
  // exhaustive list: all, or all in the circle nearest first).
  Choice Choose(const std::vector<std::uint32_t>& ranked, const std::vector<float>& scores,
                const PositionPrior* prior) const {
    Choice c;
    const bool exhaustive = config.retrieval == CandidateRetrieval::kExhaustive;
    if (prior == nullptr) {
      const std::size_t k = exhaustive ? ranked.size() : static_cast<std::size_t>(config.top_k);
      for (std::size_t i = 0; i < ranked.size() && c.images.size() < k; ++i) {
        c.images.push_back(ranked[i]);
        if (i < scores.size()) c.scores.push_back(scores[i]);
      }
      return c;
    }
    const std::vector<std::size_t> near = Spatial().ImagesWithin(prior->centre, prior->radius_m);
    if (exhaustive) {
      for (std::size_t n : near) c.images.push_back(static_cast<std::uint32_t>(n));
      return c;
    }
    const std::set<std::size_t> inside(near.begin(), near.end());
    for (std::size_t i = 0; i < ranked.size() && c.images.size() < static_cast<std::size_t>(config.top_k); ++i) {
      if (!inside.count(ranked[i])) continue;
      c.images.push_back(ranked[i]);
      if (i < scores.size()) c.scores.push_back(scores[i]);
    }
    return c;
  }

  // Re-orders a choice by the aligned place maps; its time is the retrieval's.
  void Rerank(const Query& q, const std::vector<float>& shift_columns, Choice* choice, StageSeconds* seconds) const {
    if (config.rerank.k <= 0 || retriever == nullptr || choice->images.size() < 2) return;
    const auto t0 = Clock::now();
    const std::size_t k = std::min(choice->images.size(), static_cast<std::size_t>(config.rerank.k));
    const std::vector<std::uint32_t> first(choice->images.begin(), choice->images.begin() + k);
    std::vector<std::optional<ViewShift>> measured;
    const std::vector<std::size_t> order =
        q.pixels ? retriever->RerankOrder(shift_columns, map, first, config.rerank, &measured)
                 : retriever->RerankOrder(q.image, map, first, config.rerank, &measured);
    const Choice before = *choice;
    for (std::size_t i = 0; i < order.size(); ++i) {
      choice->images[i] = before.images[order[i]];
      if (order[i] < before.scores.size()) choice->scores[i] = before.scores[order[i]];
    }
    choice->shifts.clear();
    if (std::any_of(measured.begin(), measured.end(), [](const auto& m) { return m.has_value(); })) {
      for (std::size_t i = 0; i < choice->images.size(); ++i) {
        choice->shifts.push_back(i < order.size() ? measured[order[i]] : std::nullopt);  // beyond K: none
      }
    }
    AddSeconds(&seconds->retrieval, SecondsSince(t0));
  }

  // The candidates a query tries first: with a prior, those inside its
  // circle (`inside` then set), unless nothing is mapped there; re-ranked.
  Choice First(const Query& q, const std::vector<std::uint32_t>& ranked, const std::vector<float>& scores,
               const PositionPrior* prior, const std::vector<float>& shift_columns, StageSeconds* seconds,
               bool* inside) const {
    Choice c = Choose(ranked, scores, prior);
    *inside = prior != nullptr && !c.images.empty();
    if (prior != nullptr && c.images.empty()) c = Choose(ranked, scores, nullptr);  // nothing mapped there
    Rerank(q, shift_columns, &c, seconds);
    return c;
  }

  // The fine stage for one query: its SIFT features matched to the
  // candidates' 3D points, RANSAC PnP and refinement (or the top-1 pose in
  // copy mode), at least `min_inliers` inliers. Counts, the covariance and
  // the message go into `result`, times into `seconds`; an unreadable
  // query fails alone.
  Attempt Fine(const Query& q, const std::vector<std::uint32_t>& candidates, int min_inliers, QueryResult* result,
               StageSeconds* seconds, std::vector<Correspondence2d3d>* matches) const {
    Attempt out;
    result->covariance.reset();
    if (config.mode == PoseMode::kCopy) {
      if (!candidates.empty()) out.pose = map.images[candidates.front()].pose;
      out.status = out.pose ? QueryStatus::kCopied : QueryStatus::kFailed;
      return out;
    }
    try {
      const auto tf = Clock::now();
      const Camera camera = CameraForQuery(q);
      const ImageFeatures features =
          q.pixels ? ExtractSiftFeatures(GrayPixels(*q.pixels).data(), q.pixels->width, q.pixels->height, config.sift)
                   : ExtractSiftFeatures(q.image, config.sift);
      seconds->features = SecondsSince(tf);
      std::vector<CandidateFeatures> cf;
      cf.reserve(candidates.size());
      for (std::uint32_t c : candidates) cf.push_back(CandidateFeaturesOf(map, c));
      // An exhaustive list has no order, so no top-1 to fall back to.
      std::optional<Pose> fallback;
      if (config.retrieval != CandidateRetrieval::kExhaustive && !candidates.empty()) {
        fallback = map.images[candidates.front()].pose;
      }
      LocalizerOptions fine = config.fine;
      fine.pose.min_inliers = min_inliers;
      LocalizationResult r = LocalizeQuery(camera, features, cf, fallback, fine);
      if (matches != nullptr) {
        matches->insert(matches->end(), std::make_move_iterator(r.matches.begin()),
                        std::make_move_iterator(r.matches.end()));
      }
      switch (r.status) {
        case LocalizationStatus::kRefined: out.status = QueryStatus::kRefined; break;
        case LocalizationStatus::kFallback: out.status = QueryStatus::kFallback; break;
        case LocalizationStatus::kFailed: out.status = QueryStatus::kFailed; break;
      }
      if (r.status != LocalizationStatus::kFailed) out.pose = r.pose;
      result->fine = FineStageCounts{features.size(), r.correspondences, r.inliers, r.inlier_ratio,
                                     r.mean_inlier_error_px, r.contributing};
      if (r.status == LocalizationStatus::kRefined && r.covariance) result->covariance = r.covariance;
      if (!r.message.empty()) result->message = r.message;
      seconds->matching = r.matching_seconds;
      seconds->ransac = r.ransac_seconds;
      seconds->refine = r.refine_seconds;
    } catch (const InputError& e) {
      out.status = QueryStatus::kFailed;
      result->message = e.what();
      spdlog::warn("localize: {}", e.what());
    }
    return out;
  }

  // One query: candidates (narrowed to the prior's circle when there is
  // one: the query's own or the sequence's), the fine stage, a retry with
  // the query's own top-k when the prior's candidates do not localize it,
  // and the motion's pose for a frame that localizes neither way.
  // `matches` gets the 2D-3D correspondences of every attempt (for the rig).
  QueryResult One(const Query& q, const SequencePrior* sequence, std::vector<Correspondence2d3d>* matches) const {
    const auto t0 = Clock::now();
    QueryResult r;
    r.name = q.name;
    StageSeconds seconds;
    std::vector<float> scores;
    const bool priors = sequence != nullptr || q.prior.has_value();
    std::vector<float> shift_columns;
    const std::vector<std::uint32_t> ranked = Ranked(q, priors, &scores, &r.message, &seconds, &shift_columns);
    const std::optional<PositionPrior> prior = q.prior ? q.prior : sequence ? sequence->Predict(q.time_s)
                                                                           : std::nullopt;
    bool inside = false;
    Choice choice = First(q, ranked, scores, prior ? &*prior : nullptr, shift_columns, &seconds, &inside);
    CandidatesFrom used = inside ? CandidatesFrom::kPrior : CandidatesFrom::kGlobal;
    if (prior) r.prior = *prior;
    // With the prior's candidates fewer inliers may do, if the pose agrees
    // with the motion (PoseAgreesWithPrior); any pose must agree with it.
    const std::optional<Pose> motion = sequence ? sequence->PredictPose(q.camera_key, q.time_s) : std::nullopt;
    const int min_inliers = config.fine.pose.min_inliers;
    const auto stands = [&](const Attempt& a, const QueryResult& l) {
      if (a.status == QueryStatus::kCopied) return true;
      if (a.status != QueryStatus::kRefined) return false;
      return !prior || PoseAgreesWithPrior(*prior, motion, *a.pose, l.fine ? l.fine->inliers : 0, min_inliers,
                                           NearReference(*a.pose), config.prior);
    };
    const int first_min_inliers =
        used == CandidatesFrom::kPrior ? std::min(min_inliers, config.prior.weak_min_inliers) : min_inliers;
    Attempt result = Fine(q, choice.images, first_min_inliers, &r, &seconds, matches);
    bool accepted = stands(result, r);
    if (!accepted && result.status == QueryStatus::kRefined) {
      r.rejected = "a pose from " + std::to_string(r.fine ? r.fine->inliers : 0) + " inliers off the prior";
      result = {std::nullopt, QueryStatus::kFailed};
      if (config.retrieval != CandidateRetrieval::kExhaustive && !choice.images.empty()) {
        result = {map.images[choice.images.front()].pose, QueryStatus::kFallback};
      }
    }
    if (!accepted && used == CandidatesFrom::kPrior && config.mode == PoseMode::kRefine) {
      // Off the prior (a wrong fix, a gap): the query's own top-k, kept if it localizes.
      Choice global = Choose(ranked, scores, nullptr);
      Rerank(q, shift_columns, &global, &seconds);
      QueryResult retry = r;
      retry.message.clear();
      retry.rejected.clear();
      StageSeconds retry_seconds;
      const Attempt retried = Fine(q, global.images, min_inliers, &retry, &retry_seconds, matches);
      for (auto [stage, from] : {std::pair{&seconds.features, &retry_seconds.features},
                                 std::pair{&seconds.matching, &retry_seconds.matching},
                                 std::pair{&seconds.ransac, &retry_seconds.ransac},
                                 std::pair{&seconds.refine, &retry_seconds.refine}}) {
        if (*from) AddSeconds(stage, **from);
      }
      if (stands(retried, retry)) {
        accepted = true;
        result = retried;
        choice = std::move(global);
        r = std::move(retry);
        used = CandidatesFrom::kGlobalAfterPrior;
      }
    }
    if (!accepted && motion) {
      // A frame that localizes neither way (blank, blurred): where the
      // vehicle's motion puts this camera.
      result = {*motion, QueryStatus::kPredicted};
      used = CandidatesFrom::kMotion;
    }
    if (priors) r.candidates_from = used;
    r.candidates = CandidatesOf(choice);
    r.reranked = !choice.shifts.empty();
    r.status = result.status;
    // The uncertainty of a pose that was rejected or retried is not this one's.
    if (r.status != QueryStatus::kRefined) r.covariance.reset();
    r.pose = result.pose;
    seconds.total = SecondsSince(t0);
    r.seconds = seconds;
    return r;
  }

  // The cameras of a frame that did not localize alone, localized with the
  // whole frame: GP3P over every camera's correspondences, the rig pose
  // refined with all of them, each such camera's pose from the rig's
  // (status kRig). With one camera's matches alone this puts the other
  // camera where the rig says it is. Only the `scored` members' results
  // change (the others are cameras brought in to help, `extra_seconds`
  // their cost); a rig pose off the map or, with a sequence, one that
  // disagrees with its prior is not used.
  void AsRig(const std::vector<const Query*>& frame, const std::vector<bool>& scored, double time_s,
             const SequencePrior* sequence, const std::vector<std::vector<Correspondence2d3d>>& matches,
             double extra_seconds, std::vector<QueryResult>* results) const {
    if (frame.size() < 2) return;
    const auto t0 = Clock::now();
    std::vector<RigCamera> cameras;
    std::vector<int> camera_of(frame.size(), -1);
    std::vector<RigCorrespondence> corr;
    for (std::size_t k = 0; k < frame.size(); ++k) {
      const auto it = config.rig->cam_from_rig.find(frame[k]->camera_key);
      if (it == config.rig->cam_from_rig.end()) continue;
      Camera camera = frame[k]->camera;
      try {
        camera = CameraForQuery(*frame[k]);
      } catch (const InputError&) {
        // Unreadable: no matches of its own, but the rig can still place it.
      }
      camera_of[k] = static_cast<int>(cameras.size());
      cameras.push_back({camera, it->second});
      for (const Correspondence2d3d& m : matches[k]) corr.push_back({camera_of[k], m});
    }
    if (cameras.size() < 2) return;
    const RigPoseResult rig = EstimateRigPose(cameras, corr, config.fine.pose);
    const double seconds = SecondsSince(t0) + extra_seconds;
    RigOutcome outcome;
    outcome.correspondences = corr.size();
    outcome.success = rig.success;
    if (rig.success) {
      outcome.inliers = rig.inliers.size();
      for (std::size_t k = 0; k < frame.size(); ++k) {
        if (camera_of[k] >= 0) outcome.inliers_per_camera[frame[k]->name] = rig.inliers_per_camera[camera_of[k]];
      }
    } else {
      outcome.message = rig.failure;
    }
    const std::optional<PositionPrior> prior = sequence ? sequence->Predict(time_s) : std::nullopt;
    for (std::size_t k = 0; k < frame.size(); ++k) {
      QueryResult& r = (*results)[k];
      if (!scored[k] || r.status == QueryStatus::kRefined || camera_of[k] < 0) continue;
      r.rig = outcome;
      r.seconds.rig = seconds;
      r.seconds.total += seconds;
      if (!rig.success) continue;
      const Pose pose = rig.CameraPose(cameras, camera_of[k]);
      const bool near_reference = NearReference(pose);
      if (!near_reference && !prior) {
        r.rig->rejected = "off the map";
        continue;
      }
      if (prior && !PoseAgreesWithPrior(*prior, sequence->PredictPose(frame[k]->camera_key, time_s), pose,
                                        static_cast<int>(rig.inliers.size()), config.fine.pose.min_inliers,
                                        near_reference, sequence->options())) {
        r.rig->rejected = "off the prior";
        continue;
      }
      r.status = QueryStatus::kRig;
      r.pose = pose;
    }
  }
};

namespace {

// A refined (or rig) pose becomes a fix of the sequence prior.
void AddFix(SequencePrior* sequence, const Query& q, QueryStatus status, const std::optional<Pose>& pose) {
  if (sequence == nullptr || !pose) return;
  if (status == QueryStatus::kRefined || status == QueryStatus::kRig) {
    sequence->AddFix(q.name, q.camera_key, q.time_s, *pose);
  }
}

}  // namespace

Localizer::Localizer(const ReferenceMap& map, const Retriever* retriever, LocalizerConfig config)
    : map_(map), retriever_(retriever), config_(std::move(config)) {
  CheckLocalizerConfig(config_);
  if (config_.retrieval == CandidateRetrieval::kIndex) {
    if (retriever_ == nullptr) throw InputError("candidates from a retrieval index need a Retriever (an index)");
    retriever_->CheckBuiltFor(map_);
    if (config_.rerank.k > 0 && !retriever_->CanRerank()) {
      throw InputError("--rerank needs an index of PROCA place codes; " + retriever_->path().string() + " holds " +
                       retriever_->Method());
    }
  } else {
    retriever_ = nullptr;  // not used
  }
  impl_ = std::make_unique<Impl>(map_, retriever_, config_);
}

Localizer::~Localizer() = default;

Localizer::Localizer(Localizer&& other) noexcept
    : map_(other.map_), retriever_(other.retriever_), config_(std::move(other.config_)) {
  // The implementation refers to the config it was made with.
  impl_ = std::make_unique<Impl>(map_, retriever_, config_);
}

QueryResult Localizer::Localize(const Query& query) const { return Frame({query}, {}, {}, nullptr).front(); }

std::vector<QueryResult> Localizer::LocalizeFrame(const std::vector<Query>& cameras, const std::vector<Query>& helpers,
                                                  const std::vector<std::optional<KnownResult>>& known) const {
  return Frame(cameras, helpers, known, nullptr);
}

std::vector<Candidate> Localizer::Retrieve(const Query& query, std::vector<float>* code) const {
  StageSeconds seconds;
  std::vector<float> scores;
  std::string message;
  std::vector<float> shift_columns;
  const std::vector<std::uint32_t> ranked =
      impl_->Ranked(query, query.prior.has_value(), &scores, &message, &seconds, &shift_columns, code);
  if (!message.empty()) throw InputError(message);
  bool inside = false;
  return CandidatesOf(impl_->First(query, ranked, scores, query.prior ? &*query.prior : nullptr, shift_columns,
                                   &seconds, &inside));
}

std::vector<float> Localizer::Encode(const std::filesystem::path& image) const {
  if (retriever_ == nullptr) throw InputError("Encode needs a localizer with a retrieval index");
  return retriever_->Encode(image);
}

std::vector<float> Localizer::Encode(const ColorImage& image) const {
  if (retriever_ == nullptr) throw InputError("Encode needs a localizer with a retrieval index");
  return retriever_->Encode(image);
}

std::vector<QueryResult> Localizer::Frame(const std::vector<Query>& cameras, const std::vector<Query>& helpers,
                                          const std::vector<std::optional<KnownResult>>& known,
                                          SequencePrior* sequence) const {
  std::vector<const Query*> fresh;
  std::vector<QueryResult> results;
  std::vector<std::vector<Correspondence2d3d>> matches;
  const bool rig = config_.rig.has_value();
  const auto localize = [&](const Query& q) {
    matches.emplace_back();
    results.push_back(impl_->One(q, sequence, rig ? &matches.back() : nullptr));
  };
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    if (i < known.size() && known[i]) {
      // A camera localized earlier still feeds the prior of the ones after it.
      AddFix(sequence, cameras[i], known[i]->status, known[i]->pose);
      continue;
    }
    localize(cameras[i]);
    fresh.push_back(&cameras[i]);
    AddFix(sequence, cameras[i], results.back().status, results.back().pose);
  }
  const bool alone_failed = std::any_of(results.begin(), results.end(),
                                        [](const QueryResult& r) { return r.status != QueryStatus::kRefined; });
  if (rig && alone_failed && !cameras.empty()) {
    // The frame's other cameras are localized to lend their matches.
    const double t = cameras.front().time_s;
    std::vector<const Query*> members = fresh;
    std::vector<bool> scored(fresh.size(), true);
    double extra_seconds = 0;
    for (const Query& helper : helpers) {
      if (std::any_of(fresh.begin(), fresh.end(), [&](const Query* f) { return f->name == helper.name; })) continue;
      localize(helper);
      extra_seconds += results.back().seconds.total;
      members.push_back(&helper);
      scored.push_back(false);
    }
    impl_->AsRig(members, scored, t, sequence, matches, extra_seconds, &results);
    for (std::size_t k = 0; k < fresh.size(); ++k) {
      if (results[k].status == QueryStatus::kRig) AddFix(sequence, *fresh[k], results[k].status, results[k].pose);
    }
  }
  results.resize(fresh.size());
  return results;
}

SequenceLocalizer::SequenceLocalizer(const ReferenceMap& map, const Retriever* retriever, LocalizerConfig config)
    : localizer_(map, retriever, config), sequence_(localizer_.config().prior) {}

QueryResult SequenceLocalizer::Localize(const Query& query) {
  return localizer_.Frame({query}, {}, {}, &sequence_).front();
}

std::vector<QueryResult> SequenceLocalizer::LocalizeFrame(const std::vector<Query>& cameras,
                                                          const std::vector<Query>& helpers,
                                                          const std::vector<std::optional<KnownResult>>& known) {
  return localizer_.Frame(cameras, helpers, known, &sequence_);
}

void SequenceLocalizer::AddFix(const Query& query, const Pose& pose) {
  sequence_.AddFix(query.name, query.camera_key, query.time_s, pose);
}

}  // namespace proca
