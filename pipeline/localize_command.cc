// proca localize: queries against a reference map, coarse to fine. The
// candidates come from a retrieval index (`proca index`), from an oracle
// (ground truth, for diagnosis) or are every reference image (small maps);
// with --sequence, a traversal's queries go in time order and each one's
// candidates are narrowed to where the earlier ones put the vehicle. Each
// query is one JSONL line, so an interrupted run resumes where it stopped;
// the submission file is written at the end.
#include <algorithm>
#include <chrono>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <set>
#include <tuple>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "core/input_error.h"
#include "core/output_lock.h"
#include "core/statistics.h"
#include "core/text_io.h"
#include "dataset/cmu_dataset.h"
#include "dataset/image_header.h"
#include "dataset/pose_list_io.h"
#include "eval/accuracy_table.h"
#include "geometry/pose_error.h"
#include "localization/map_candidates.h"
#include "localization/query_localizer.h"
#include "localization/query_rig.h"
#include "localization/rig_absolute_pose.h"
#include "localization/sequence_prior.h"
#include "mapping/map_builder.h"
#include "mapping/point_cloud.h"
#include "pipeline/commands.h"
#include "pipeline/localize_log.h"
#include "pipeline/option_checks.h"
#include "pipeline/progress_bar.h"
#include "pipeline/query_set.h"
#include "pipeline/query_subset.h"
#include "retrieval/retrieval_index.h"

namespace proca {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct LocalizeOptions {
  fs::path map, dataset, queries, query_images, truth, out, log, report, index;
  int slice = -1;
  std::string retrieval = "oracle";
  std::string mode = "refine";
  int top_k = 10;
  bool same_camera = false;
  double oracle_max_angle_deg = 60;
  std::size_t limit = 0;
  int query_stride = 1;
  bool sequence = false;
  SequencePriorOptions prior;
  bool rig = false;
  fs::path rig_file;
  SiftOptions sift;
  LocalizerOptions localizer;
};

double Seconds(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// The camera for the image as it is on disk: intrinsics given for another
// resolution of the same aspect are rescaled.
Camera CameraForImage(const QueryItem& q) {
  const ImageFileCheck check = CheckImageFile(q.image);
  const std::optional<ImageSize>& size = check.size;
  if (!size) throw InputError::InFile(q.image.string(), "cannot read the query image");
  if (!check.complete) throw InputError::InFile(q.image.string(), "query image is cut short (truncated)");
  if (size->width == q.camera.width() && size->height == q.camera.height()) return q.camera;
  const double ax = static_cast<double>(size->width) / q.camera.width();
  const double ay = static_cast<double>(size->height) / q.camera.height();
  if (std::abs(ax - ay) > 1e-3 * ax) {
    throw InputError::InFile(q.image.string(), "image is " + std::to_string(size->width) + "x" +
                                                   std::to_string(size->height) + " but its camera is " +
                                                   std::to_string(q.camera.width()) + "x" +
                                                   std::to_string(q.camera.height()) + " (another aspect ratio)");
  }
  return q.camera.Rescaled(size->width, size->height);
}

// Everything a query's result depends on besides the query: the map, where
// the candidates come from, and every feature, matching and pose option
// (threads excepted: results do not depend on them). A resumed run must
// agree on all of it, or one submission would mix two runs.
json ResultSettings(const LocalizeOptions& options, const ReferenceMap& map) {
  json s = {{"map", MapFingerprint(map)},
            {"retrieval", options.retrieval},
            {"mode", options.mode},
            {"top_k", options.top_k},
            {"same_camera", options.same_camera}};
  if (options.sequence) {
    s["sequence"] = {{"radius_m", options.prior.radius_m},
                     {"growth_m_per_s", options.prior.growth_m_per_s},
                     {"max_speed_m_per_s", options.prior.max_speed_m_per_s},
                     {"max_gap_s", options.prior.max_gap_s},
                     {"weak_min_inliers", options.prior.weak_min_inliers},
                     {"max_rotation_deg", options.prior.max_rotation_deg}};
  }
  if (options.retrieval == "index") s["index"] = std::to_string(FolderFingerprint(options.index));
  if (options.retrieval == "oracle") s["oracle_max_angle_deg"] = options.oracle_max_angle_deg;
  if (options.mode == "refine") {
    const AbsolutePoseOptions& p = options.localizer.pose;
    s["sift"] = {{"max_features", options.sift.max_features},
                 {"contrast_threshold", options.sift.contrast_threshold},
                 {"edge_threshold", options.sift.edge_threshold}};
    s["matching"] = {{"ratio", options.localizer.matching.ratio},
                     {"mutual", options.localizer.matching.mutual},
                     {"max_distance", options.localizer.matching.max_distance}};
    s["pose"] = {{"max_error_px", p.max_error_px},
                 {"max_iterations", p.max_iterations},
                 {"confidence", p.confidence},
                 {"min_inliers", p.min_inliers},
                 {"seed", p.seed},
                 {"refine", p.refine},
                 {"loss", p.refinement.loss == RobustLoss::kCauchy ? "cauchy" : "huber"},
                 {"loss_scale_px", p.refinement.loss_scale_px},
                 {"refine_iterations", p.refinement.max_iterations}};
  }
  return s;
}

// The queries the options select (a dataset slice or a list, every
// --query-stride-th, the first --limit), checked against what the chosen
// retrieval needs.
std::vector<QueryItem> SelectQueries(const LocalizeOptions& options) {
  std::vector<QueryItem> queries;
  if (!options.dataset.empty()) {
    if (options.slice < 0) throw InputError("--dataset needs --slice N");
    queries = QueriesFromCmuSlice(options.dataset, options.slice);
  } else if (!options.queries.empty()) {
    if (options.query_images.empty()) throw InputError("--queries needs --query-images DIR");
    queries = QueriesFromList(options.queries, options.query_images, options.truth);
  } else {
    throw InputError("give --dataset DIR --slice N, or --queries LIST --query-images DIR");
  }
  KeepEveryNth(queries, options.query_stride);
  if (options.limit > 0 && queries.size() > options.limit) {
    queries.erase(queries.begin() + static_cast<std::ptrdiff_t>(options.limit), queries.end());
  }
  if (options.retrieval == "oracle") {
    for (const QueryItem& q : queries) {
      if (!q.truth) throw InputError("--retrieval oracle needs the ground truth of query " + q.name);
    }
  }
  return queries;
}

// Where a query's candidate reference images come from: the index's top-k,
// the oracle's (from the ground truth), or every image of the map.
class CandidateSource {
 public:
  CandidateSource(const LocalizeOptions& options, const ReferenceMap& map) : options_(options), map_(map) {
    if (options.retrieval != "index") return;
    index_ = RetrievalIndex::Load(options.index);
    index_->CheckBuiltFor(map, "index " + options.index.string());
    for (std::uint32_t i = 0; i < map.images.size(); ++i) image_of_name_.emplace(map.images[i].name, i);
  }

  // Ranked candidates (map image indices), the top k or, with `all`, every
  // image the retrieval ranks (a position prior then picks among them);
  // the index's scores go into `scores`, its time into `seconds`. A query
  // the index cannot encode gets none, and its message.
  std::vector<std::uint32_t> For(const QueryItem& q, bool all, std::vector<float>* scores, json* line,
                                 json* seconds) {
    std::vector<std::uint32_t> candidates;
    const int k = all ? static_cast<int>(map_.images.size()) : options_.top_k;
    if (options_.retrieval == "index") {
      const auto tr = std::chrono::steady_clock::now();
      try {
        const std::vector<float> d = index_->descriptor().Encode(q.image);
        for (const RetrievalHit& h : index_->Search(d, k, options_.same_camera ? q.camera_key : "")) {
          candidates.push_back(image_of_name_.at(h.name));
          scores->push_back(h.score);
        }
      } catch (const InputError& e) {
        (*line)["message"] = e.what();  // the query fails later, with no candidates
      }
      (*seconds)["retrieval"] = Seconds(tr);
    } else if (options_.retrieval == "oracle") {
      OracleOptions oracle;
      oracle.k = k;
      oracle.max_view_angle_deg = options_.oracle_max_angle_deg;
      if (options_.same_camera) {
        for (std::uint32_t c = 0; c < map_.cameras.size(); ++c) {
          if (map_.cameras[c].key == q.camera_key) oracle.camera = c;
        }
      }
      candidates = OracleCandidates(map_, *q.truth, oracle);
    } else {
      for (std::uint32_t i = 0; i < map_.images.size(); ++i) candidates.push_back(i);
    }
    return candidates;
  }

 private:
  const LocalizeOptions& options_;
  const ReferenceMap& map_;
  std::optional<RetrievalIndex> index_;
  std::map<std::string, std::uint32_t> image_of_name_;
};

struct QueryPose {
  std::optional<Pose> pose;
  std::string status;
};

// The order the queries are localized in: as selected or, with --sequence
// or --rig, by the time in their CMU names (the cameras of one frame together), so
// that every query's prior comes from the ones before it. `times` gets each
// query's time in seconds.
std::vector<std::size_t> LocalizationOrder(const std::vector<QueryItem>& queries, bool sequence,
                                           std::vector<double>* times) {
  std::vector<std::size_t> order(queries.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  times->assign(queries.size(), 0.0);
  if (!sequence) return order;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    try {
      (*times)[i] = 1e-6 * static_cast<double>(ParseCmuImageName(queries[i].name).timestamp_us);
    } catch (const InputError&) {
      throw InputError("--sequence and --rig order the queries by the time in CMU names "
                       "(img_N_cK_<microseconds>us.jpg); " + queries[i].name + " has none");
    }
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::tie((*times)[a], queries[a].camera_key) < std::tie((*times)[b], queries[b].camera_key);
  });
  return order;
}

// The units the queries are localized in, in `order`: with a rig, the
// queries that share a time (one frame of the rig's cameras); else each
// query alone.
std::vector<std::vector<std::size_t>> Frames(const std::vector<std::size_t>& order, const std::vector<double>& times,
                                             bool rig) {
  std::vector<std::vector<std::size_t>> frames;
  for (const std::size_t i : order) {
    if (rig && !frames.empty() && times[frames.back().front()] == times[i]) {
      frames.back().push_back(i);
    } else {
      frames.push_back({i});
    }
  }
  return frames;
}

// A query's candidates: the first top-k of the ranking, or with a prior
// the first top-k of those whose camera centre lies in the prior's circle
// (for an unranked exhaustive list: all, or all in the circle nearest first).
struct CandidateChoice {
  std::vector<std::uint32_t> images;
  json scores = json::array();
};
CandidateChoice ChooseCandidates(const std::vector<std::uint32_t>& ranked, const std::vector<float>& scores,
                                 const PositionPrior* prior, const MapSpatialIndex* spatial,
                                 const LocalizeOptions& options) {
  CandidateChoice c;
  if (prior == nullptr) {
    // An exhaustive list is every reference image, not its first k.
    const std::size_t k = options.retrieval == "exhaustive" ? ranked.size() : static_cast<std::size_t>(options.top_k);
    for (std::size_t i = 0; i < ranked.size() && c.images.size() < k; ++i) {
      c.images.push_back(ranked[i]);
      if (i < scores.size()) c.scores.push_back(scores[i]);
    }
    return c;
  }
  const std::vector<std::size_t> near = spatial->ImagesWithin(prior->centre, prior->radius_m);
  if (options.retrieval == "exhaustive") {
    for (std::size_t n : near) c.images.push_back(static_cast<std::uint32_t>(n));
    return c;
  }
  const std::set<std::size_t> inside(near.begin(), near.end());
  for (std::size_t i = 0; i < ranked.size() && c.images.size() < static_cast<std::size_t>(options.top_k); ++i) {
    if (!inside.count(ranked[i])) continue;
    c.images.push_back(ranked[i]);
    if (i < scores.size()) c.scores.push_back(scores[i]);
  }
  return c;
}

// The fine stage for one query: its SIFT features matched to the
// candidates' 3D points, RANSAC PnP and refinement (or the top-1 pose in
// copy mode). Counts and times go into `line` / `seconds`; an unreadable
// query fails alone.
QueryPose LocalizeOne(const QueryItem& q, const std::vector<std::uint32_t>& candidates, const ReferenceMap& map,
                      const LocalizeOptions& options, json* line, json* seconds,
                      std::vector<Correspondence2d3d>* matches = nullptr) {
  QueryPose out;
  if (options.mode == "copy") {
    if (!candidates.empty()) out.pose = map.images[candidates.front()].pose;
    out.status = out.pose ? "copied" : "failed";
    return out;
  }
  try {
    const auto tf = std::chrono::steady_clock::now();
    const Camera camera = CameraForImage(q);
    const ImageFeatures features = ExtractSiftFeatures(q.image, options.sift);
    (*seconds)["features"] = Seconds(tf);
    std::vector<CandidateFeatures> cf;
    cf.reserve(candidates.size());
    for (std::uint32_t c : candidates) cf.push_back(CandidateFeaturesOf(map, c));
    // An exhaustive list has no order, so no top-1 to fall back to.
    std::optional<Pose> fallback;
    if (options.retrieval != "exhaustive" && !candidates.empty()) fallback = map.images[candidates.front()].pose;
    LocalizationResult r = LocalizeQuery(camera, features, cf, fallback, options.localizer);
    if (matches != nullptr) {
      matches->insert(matches->end(), std::make_move_iterator(r.matches.begin()),
                      std::make_move_iterator(r.matches.end()));
    }
    out.status = std::string(LocalizationStatusName(r.status));
    if (r.status != LocalizationStatus::kFailed) out.pose = r.pose;
    (*line)["features"] = features.size();
    (*line)["correspondences"] = r.correspondences;
    (*line)["inliers"] = r.inliers;
    (*line)["inlier_ratio"] = r.inlier_ratio;
    (*line)["mean_inlier_error_px"] = r.mean_inlier_error_px;
    json contributing = json::array();
    for (std::uint32_t c : r.contributing) contributing.push_back(map.images[c].name);
    (*line)["contributing"] = contributing;
    if (!r.message.empty()) (*line)["message"] = r.message;
    (*seconds)["matching"] = r.matching_seconds;
    (*seconds)["ransac"] = r.ransac_seconds;
    (*seconds)["refine"] = r.refine_seconds;
  } catch (const InputError& e) {
    out.status = "failed";
    (*line)["message"] = e.what();
    spdlog::warn("localize: {}", e.what());
  }
  return out;
}

// A query's pose in its log line, with its errors where the truth is known.
void SetPose(const QueryItem& q, const Pose& pose, json* line) {
  (*line)["pose"] = PoseJson(pose);
  if (q.truth) {
    const PoseError e = ComputePoseError(pose, *q.truth);
    (*line)["position_error_m"] = e.position_m;
    (*line)["rotation_error_deg"] = e.rotation_deg;
  }
}

// One query, as its log line: candidates (narrowed to the prior's circle
// when `sequence` has one), the fine stage, a retry with the query's own
// top-k when the prior's candidates do not localize it, and the motion's
// pose for a frame that localizes neither way.
// `matches` gets the 2D-3D correspondences of every attempt (for the rig).
json LocalizeLine(const QueryItem& q, double time_s, const SequencePrior* sequence, const MapSpatialIndex* spatial,
                  const ReferenceMap& map, const LocalizeOptions& options, CandidateSource* source,
                  std::vector<Correspondence2d3d>* matches) {
  const auto t0 = std::chrono::steady_clock::now();
  json line = {{"name", q.name}, {"retrieval", options.retrieval}, {"mode", options.mode}, {"top_k", options.top_k}};
  json seconds;
  std::vector<float> scores;
  const std::vector<std::uint32_t> ranked = source->For(q, sequence != nullptr, &scores, &line, &seconds);
  std::optional<PositionPrior> prior = sequence ? sequence->Predict(time_s) : std::nullopt;
  CandidateChoice choice = ChooseCandidates(ranked, scores, prior ? &*prior : nullptr, spatial, options);
  json used = "global";
  if (prior) {
    line["prior"] = {{"centre", {prior->centre.x(), prior->centre.y(), prior->centre.z()}},
                     {"radius_m", prior->radius_m},
                     {"from", prior->last_fix},
                     {"constant_velocity", prior->constant_velocity}};
    if (choice.images.empty()) {
      choice = ChooseCandidates(ranked, scores, nullptr, spatial, options);  // nothing mapped there
    } else {
      used = "prior";
    }
  }
  // With the prior's candidates fewer inliers may do, if the pose agrees
  // with the motion (PoseAgreesWithPrior); any pose must agree with it.
  const std::optional<Pose> motion = sequence ? sequence->PredictPose(q.camera_key, time_s) : std::nullopt;
  const int min_inliers = options.localizer.pose.min_inliers;
  const auto stands = [&](const QueryPose& r, const json& l) {
    if (r.status == "copied") return true;
    if (r.status != "refined") return false;
    return !prior || PoseAgreesWithPrior(*prior, motion, *r.pose, l.value("inliers", 0), min_inliers,
                                         sequence->options());
  };
  LocalizeOptions with_prior = options;
  if (used == "prior") {
    with_prior.localizer.pose.min_inliers = std::min(min_inliers, sequence->options().weak_min_inliers);
  }
  QueryPose result = LocalizeOne(q, choice.images, map, with_prior, &line, &seconds, matches);
  bool accepted = stands(result, line);
  if (!accepted && result.status == "refined") {
    line["rejected"] = "a pose from " + std::to_string(line.value("inliers", 0)) + " inliers off the prior";
    result = {std::nullopt, "failed"};
    if (options.retrieval != "exhaustive" && !choice.images.empty()) {
      result = {map.images[choice.images.front()].pose, "fallback"};
    }
  }
  if (!accepted && used == "prior" && options.mode == "refine") {
    // Off the prior (a wrong fix, a gap): the query's own top-k, kept if it localizes.
    CandidateChoice global = ChooseCandidates(ranked, scores, nullptr, spatial, options);
    json retry_line = line, retry_seconds;
    retry_line.erase("message");
    retry_line.erase("rejected");
    const QueryPose retried = LocalizeOne(q, global.images, map, options, &retry_line, &retry_seconds, matches);
    for (const auto& [stage, t] : retry_seconds.items()) seconds[stage] = seconds.value(stage, 0.0) + t.get<double>();
    if (stands(retried, retry_line)) {
      accepted = true;
      result = retried;
      choice = std::move(global);
      line = retry_line;
      used = "global after the prior";
    }
  }
  if (!accepted && motion) {
    // A frame that localizes neither way (blank, blurred): where the
    // vehicle's motion puts this camera.
    result = {*motion, "predicted"};
    used = "motion";
  }
  if (sequence) line["candidates_from"] = used;
  json names = json::array();
  for (std::uint32_t c : choice.images) names.push_back(map.images[c].name);
  line["candidates"] = names;
  if (options.retrieval == "index") line["scores"] = choice.scores;
  line["status"] = result.status;
  if (result.pose) SetPose(q, *result.pose, &line);
  seconds["total"] = Seconds(t0);
  line["seconds"] = seconds;
  return line;
}

// With --rig: the cameras of a frame that did not localize alone,
// localized with the whole frame — GP3P over every camera's
// correspondences, the rig pose refined with all of them, each such
// camera's pose from the rig's (status "rig"). With one camera's matches
// alone this puts the other camera where the rig says it is. Only the
// `scored` members' lines change (the others are the frame's cameras
// brought in to help, and `extra_seconds` their cost); a rig pose that
// disagrees with the sequence prior is not used.
void LocalizeFrameAsRig(const std::vector<const QueryItem*>& frame, const std::vector<bool>& scored,
                        const QueryRig& rig, double time_s, const SequencePrior* sequence,
                        const LocalizeOptions& options, const std::vector<std::vector<Correspondence2d3d>>& matches,
                        double extra_seconds, std::vector<json>* lines) {
  if (frame.size() < 2) return;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<RigCamera> cameras;
  std::vector<int> camera_of(frame.size(), -1);
  std::vector<RigCorrespondence> corr;
  for (std::size_t k = 0; k < frame.size(); ++k) {
    const auto it = rig.cam_from_rig.find(frame[k]->camera_key);
    if (it == rig.cam_from_rig.end()) continue;
    Camera camera = frame[k]->camera;
    try {
      camera = CameraForImage(*frame[k]);
    } catch (const InputError&) {
      // Unreadable: no matches of its own, but the rig can still place it.
    }
    camera_of[k] = static_cast<int>(cameras.size());
    cameras.push_back({camera, it->second});
    for (const Correspondence2d3d& m : matches[k]) corr.push_back({camera_of[k], m});
  }
  if (cameras.size() < 2) return;
  const RigPoseResult r = EstimateRigPose(cameras, corr, options.localizer.pose);
  const double seconds = Seconds(t0) + extra_seconds;
  json rig_line = {{"correspondences", corr.size()}};
  if (r.success) {
    rig_line["inliers"] = r.inliers.size();
    json per_camera = json::object();
    for (std::size_t k = 0; k < frame.size(); ++k) {
      if (camera_of[k] >= 0) per_camera[frame[k]->name] = r.inliers_per_camera[camera_of[k]];
    }
    rig_line["inliers_per_camera"] = per_camera;
  } else {
    rig_line["message"] = r.failure;
  }
  const std::optional<PositionPrior> prior = sequence ? sequence->Predict(time_s) : std::nullopt;
  for (std::size_t k = 0; k < frame.size(); ++k) {
    json& line = (*lines)[k];
    if (!scored[k] || line["status"] == "refined" || camera_of[k] < 0) continue;
    line["rig"] = rig_line;
    line["seconds"]["rig"] = seconds;
    line["seconds"]["total"] = line["seconds"].value("total", 0.0) + seconds;
    if (!r.success) continue;
    const Pose pose = r.CameraPose(cameras, camera_of[k]);
    if (prior && !PoseAgreesWithPrior(*prior, sequence->PredictPose(frame[k]->camera_key, time_s), pose,
                                      static_cast<int>(r.inliers.size()), options.localizer.pose.min_inliers,
                                      sequence->options())) {
      line["rig"]["rejected"] = "off the prior";
      continue;
    }
    line["status"] = "rig";
    SetPose(*frame[k], pose, &line);
  }
}

// The submission (in query order; queries without a pose are left out, the
// benchmark counts them as failures), the report, and the printed summary
// with the accuracy where the queries have ground truth.
void Summarize(const LocalizeOptions& options, const std::vector<QueryItem>& queries,
               const std::map<std::string, json>& done, const fs::path& store, const CommandIo& io) {
  std::vector<NamedPose> poses;
  std::map<std::string, int> status_counts;
  std::map<std::string, std::vector<double>> stage_seconds;
  std::vector<GroupedOutcome> outcomes;
  bool any_truth = false;
  for (const QueryItem& q : queries) {
    const json& j = done.at(q.name);
    ++status_counts[j["status"].get<std::string>()];
    const std::optional<Pose> pose = PoseFromJson(j);
    if (pose) poses.push_back({q.name, *pose});
    if (j.contains("seconds")) {
      for (const auto& [stage, s] : j["seconds"].items()) stage_seconds[stage].push_back(s.get<double>());
    }
    if (q.truth) {
      any_truth = true;
      GroupedOutcome g{q.condition.empty() ? "-" : q.condition, std::nullopt};
      if (pose) g.error = ComputePoseError(*pose, *q.truth);
      outcomes.push_back(g);
    }
  }
  WriteSubmission(options.out, poses);

  json report = {{"queries", queries.size()}, {"map", store.string()},  {"retrieval", options.retrieval},
                 {"mode", options.mode},      {"top_k", options.top_k}, {"status", status_counts}};
  json medians;
  for (const auto& [stage, v] : stage_seconds) medians[stage] = Median(v);
  report["median_seconds"] = medians;
  std::string summary;
  for (const auto& [s, n] : status_counts) summary += (summary.empty() ? "" : ", ") + std::to_string(n) + " " + s;
  io.err << "localize: " << queries.size() << " queries: " << summary << "; median "
         << static_cast<int>(Median(stage_seconds["total"]) * 1000 + 0.5) << " ms per query\n";
  if (any_truth) {
    json rows = json::array();
    std::vector<AccuracyRow> table = AccuracyByGroup(outcomes, {"Overcast", "Sunny", "Low Sun", "Cloudy", "Snow"});
    // Queries without a CMU condition form one group: the "All" row says it.
    if (table.size() == 2 && table.front().group == "-") table.erase(table.begin());
    for (const AccuracyRow& r : table) {
      rows.push_back({{"group", r.group},
                      {"queries", r.accuracy.num_queries},
                      {"within", {r.accuracy.Fraction(0), r.accuracy.Fraction(1), r.accuracy.Fraction(2)}},
                      {"median_position_m", r.median_position_m},
                      {"median_rotation_deg", r.median_rotation_deg}});
      io.err << "localize: " << r.group << " (" << r.accuracy.num_queries << "): " << r.accuracy.ToString()
             << " % within (0.25 m, 2°) / (0.5 m, 5°) / (5 m, 10°); median " << r.median_position_m << " m, "
             << r.median_rotation_deg << "°\n";
    }
    report["accuracy"] = rows;
  }
  if (!options.report.empty()) WriteFileAtomically(options.report, report.dump(2) + "\n");
  io.out << "wrote " << poses.size() << " poses to " << options.out.string() << '\n';
}

int Run(const LocalizeOptions& options, const CommandIo& io) {
  if (options.map.empty() || options.out.empty()) throw InputError("give --map MAP and --out POSES");
  // One run per output: two would append the same queries to one log.
  const OutputLock lock(LockFileBeside(options.out), "the localization " + options.out.string());
  if (options.retrieval == "index" && options.index.empty()) throw InputError("--retrieval index needs --index INDEX");
  if (options.same_camera && options.dataset.empty()) {
    throw InputError("--same-camera needs CMU camera ids from --dataset names; a query list has none");
  }
  if (options.mode == "copy" && options.retrieval == "exhaustive") {
    throw InputError("--mode copy needs ranked candidates (--retrieval index or oracle), not exhaustive");
  }
  if (options.mode == "copy" && (options.rig || !options.rig_file.empty())) {
    throw InputError("--rig needs --mode refine: a copied pose has no correspondences to pool");
  }
  const std::vector<QueryItem> queries = SelectQueries(options);
  std::vector<double> times;
  const bool use_rig = options.rig || !options.rig_file.empty();  // a rig file implies --rig
  const std::vector<std::size_t> order = LocalizationOrder(queries, options.sequence || use_rig, &times);
  const fs::path store = fs::is_directory(options.map) ? MapStorePath(options.map) : options.map;
  const ReferenceMap map = LoadReferenceMap(store);
  CandidateSource candidate_source(options, map);
  std::optional<QueryRig> rig;
  if (use_rig) {
    rig = options.rig_file.empty() ? MeasureRig(map) : ReadRigFile(options.rig_file);
    std::string cameras;
    for (const auto& [key, pose] : rig->cam_from_rig) cameras += (cameras.empty() ? "" : ", ") + key;
    spdlog::info("localize: rig of {} ({})", cameras,
                 rig->frames_measured > 0 ? "measured on " + std::to_string(rig->frames_measured) + " map frames"
                                          : options.rig_file.string());
  }
  spdlog::info("localize: {} queries against {} ({} images, {} points), retrieval {}, mode {}", queries.size(),
               store.string(), map.images.size(), map.points.size(), options.retrieval, options.mode);

  const fs::path log_path = options.log.empty() ? fs::path(options.out.string() + ".jsonl") : options.log;
  std::map<std::string, json> done = ResumeLog(log_path);
  std::size_t resumed = 0;
  for (const QueryItem& q : queries) resumed += done.count(q.name);
  for (const fs::path& f : {log_path, options.out}) {
    if (f.has_parent_path()) fs::create_directories(f.parent_path());
  }
  // With a rig, every query of the slice or list by time (whatever
  // --query-stride and --limit select), for the cameras a frame lends.
  std::vector<QueryItem> all_queries;
  std::multimap<double, const QueryItem*> frame_partners;
  if (rig) {
    LocalizeOptions every = options;
    every.query_stride = 1;
    every.limit = 0;
    all_queries = SelectQueries(every);
    for (const QueryItem& q : all_queries) {
      if (!rig->cam_from_rig.count(q.camera_key)) continue;
      try {
        frame_partners.emplace(1e-6 * static_cast<double>(ParseCmuImageName(q.name).timestamp_us), &q);
      } catch (const InputError&) {
        // Without a time it belongs to no frame.
      }
    }
  }
  json settings = ResultSettings(options, map);
  if (rig) {
    json cameras = json::object();
    for (const auto& [key, pose] : rig->cam_from_rig) cameras[key] = PoseJson(pose);
    settings["rig"] = cameras;
  }
  CheckResumeSettings(log_path, !done.empty(), settings);
  if (resumed > 0) spdlog::info("localize: resuming, {} queries done earlier", resumed);
  std::ofstream log(log_path, std::ios::app);
  if (!log) throw InputError::InFile(log_path.string(), "cannot write the query log");

  SequencePrior sequence(options.prior);
  std::optional<MapSpatialIndex> spatial;
  if (options.sequence) spatial.emplace(map);
  const auto add_fix = [&](const QueryItem& q, double time_s, const json& line) {
    const std::optional<Pose> pose = PoseFromJson(line);
    const std::string status = line.value("status", "");
    if (options.sequence && pose && (status == "refined" || status == "rig")) {
      sequence.AddFix(q.name, q.camera_key, time_s, *pose);
    }
  };
  ProgressBar bar(io.err, "localize", "queries", io.interactive);
  std::size_t finished = 0;
  for (const std::vector<std::size_t>& frame : Frames(order, times, rig.has_value())) {
    std::vector<const QueryItem*> fresh;
    std::vector<json> lines;
    std::vector<std::vector<Correspondence2d3d>> matches;
    for (const std::size_t i : frame) {
      const QueryItem& q = queries[i];
      if (const auto it = done.find(q.name); it != done.end()) {
        add_fix(q, times[i], it->second);  // a resumed query still feeds the prior of the ones after it
        bar.Update(++finished, queries.size());
        continue;
      }
      matches.emplace_back();
      lines.push_back(LocalizeLine(q, times[i], options.sequence ? &sequence : nullptr, spatial ? &*spatial : nullptr,
                                   map, options, &candidate_source, rig ? &matches.back() : nullptr));
      fresh.push_back(&q);
      add_fix(q, times[i], lines.back());
    }
    bool alone_failed = false;
    for (const json& l : lines) alone_failed |= l["status"] != "refined";
    if (rig && alone_failed) {
      // The frame's other cameras — resumed, or not among the selected
      // queries (--query-stride) — are localized to lend their matches.
      const double t = times[frame.front()];
      std::vector<const QueryItem*> members = fresh;
      std::vector<bool> scored(fresh.size(), true);
      double extra_seconds = 0;
      const auto [from, to] = frame_partners.equal_range(t);
      for (auto it = from; it != to; ++it) {
        const QueryItem& partner = *it->second;
        if (std::any_of(fresh.begin(), fresh.end(), [&](const QueryItem* f) { return f->name == partner.name; })) {
          continue;
        }
        matches.emplace_back();
        lines.push_back(LocalizeLine(partner, t, options.sequence ? &sequence : nullptr,
                                     spatial ? &*spatial : nullptr, map, options, &candidate_source, &matches.back()));
        extra_seconds += lines.back()["seconds"].value("total", 0.0);
        members.push_back(&partner);
        scored.push_back(false);
      }
      LocalizeFrameAsRig(members, scored, *rig, t, options.sequence ? &sequence : nullptr, options, matches,
                         extra_seconds, &lines);
      for (std::size_t k = 0; k < fresh.size(); ++k) {
        if (lines[k]["status"] == "rig") add_fix(*fresh[k], t, lines[k]);
      }
    }
    // A frame's lines together, once the rig has had its say.
    for (std::size_t k = 0; k < fresh.size(); ++k) {
      log << lines[k].dump() << '\n';
      done[fresh[k]->name] = lines[k];
    }
    log << std::flush;
    if (!log) throw InputError::InFile(log_path.string(), "cannot write the query log");
    for (std::size_t k = 0; k < fresh.size(); ++k) bar.Update(++finished, queries.size());
  }
  bar.Finish();
  Summarize(options, queries, done, store, io);
  return 0;
}

}  // namespace

void AddLocalizeCommand(CLI::App& app, CommandAction* run) {
  auto o = std::make_shared<LocalizeOptions>();
  CLI::App* cmd = app.add_subcommand("localize", "Localize query images against a reference map, coarse-to-fine: candidates, 2D-3D matching, RANSAC PnP, refinement");
  cmd->add_option("--map", o->map, "Map folder (or its map.proca)")->required();
  cmd->add_option("--dataset", o->dataset, "CMU-Seasons layout: queries of --slice");
  cmd->add_option("--slice", o->slice, "Slice number in the dataset");
  cmd->add_option("--queries", o->queries, "Query list, 'name MODEL W H params' per line (hloc style)");
  cmd->add_option("--query-images", o->query_images, "Folder the query list's names are relative to");
  cmd->add_option("--truth", o->truth, "Ground truth for --queries, 'name qw qx qy qz tx ty tz'");
  cmd->add_option("--retrieval", o->retrieval,
                  "Candidates: index (top-k of --index), oracle (from ground truth) or exhaustive (all)")
      ->capture_default_str()
      ->check(CLI::IsMember({"index", "oracle", "exhaustive"}));
  cmd->add_option("--index", o->index, "Retrieval index (from proca index) for --retrieval index");
  cmd->add_option("--top-k", o->top_k, "Candidates per query")->capture_default_str()->check(AtLeast(1));
  cmd->add_option("--mode", o->mode, "refine (2D-3D matching, RANSAC, refinement) or copy (top-1 pose)")
      ->capture_default_str()
      ->check(CLI::IsMember({"refine", "copy"}));
  cmd->add_flag("--same-camera", o->same_camera, "Index and oracle: only reference images of the query's camera");
  cmd->add_flag("--sequence", o->sequence,
                "Queries in time order (CMU names); each one's candidates near where the earlier ones put the vehicle");
  cmd->add_flag("--rig", o->rig,
                "A frame's cameras (CMU names sharing a time) localized together where one fails alone (GP3P)");
  cmd->add_option("--rig-file", o->rig_file,
                  "Rig: 'camera_id qw qx qy qz tx ty tz' per camera, relative to the rig (default: measured on map)");
  cmd->add_option("--prior-radius", o->prior.radius_m, "Sequence: prior radius right after a fix (m)")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_option("--prior-growth", o->prior.growth_m_per_s, "Sequence: radius growth per second since the fix (m/s)")
      ->capture_default_str()
      ->check(AtLeast(0));
  cmd->add_option("--prior-max-speed", o->prior.max_speed_m_per_s,
                  "Sequence: speed bound when one fix gives no velocity (m/s)")
      ->capture_default_str()
      ->check(AtLeast(0));
  cmd->add_option("--prior-max-gap", o->prior.max_gap_s, "Sequence: fixes older than this are not used (s)")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_option("--prior-min-inliers", o->prior.weak_min_inliers,
                  "Sequence: fewest inliers of a pose that agrees with the motion (up to --min-inliers)")
      ->capture_default_str()
      ->check(AtLeast(3));
  cmd->add_option("--prior-max-turn", o->prior.max_rotation_deg,
                  "Sequence: such a pose turned at most this far from the motion's (deg)")
      ->capture_default_str()
      ->check(Within(0, 180));
  cmd->add_option("--oracle-max-angle", o->oracle_max_angle_deg, "Oracle: max viewing-direction difference (deg)")
      ->capture_default_str()
      ->check(Within(0, 180));
  cmd->add_option("--out", o->out, "Submission file: name qw qx qy qz tx ty tz")->required();
  cmd->add_option("--log", o->log, "Per-query JSONL log (default: OUT.jsonl); a re-run resumes from it");
  cmd->add_option("--report", o->report, "JSON report: status counts, median stage times, accuracy");
  cmd->add_option("--limit", o->limit, "Only the first N queries");
  cmd->add_option("--query-stride", o->query_stride, "Only every Nth query name (sorted); eval takes the same option")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_option("--max-features", o->sift.max_features, "SIFT features per query")
      ->capture_default_str()
      ->check(AtLeast(1));
  cmd->add_option("--ransac-px", o->localizer.pose.max_error_px, "RANSAC inlier threshold (px)")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_option("--min-inliers", o->localizer.pose.min_inliers, "Fewer inliers: fallback or failure")
      ->capture_default_str()
      ->check(AtLeast(3));  // a pose needs three points
  cmd->add_option("--ratio", o->localizer.matching.ratio, "Matching ratio test (1: off)")
      ->capture_default_str()
      ->check(Above(0))
      ->check(Within(0, 1));
  cmd->add_option("--threads", o->localizer.threads, "Matching threads")->capture_default_str()->check(AtLeast(1));
  cmd->add_option("--seed", o->localizer.pose.seed, "RANSAC seed")->capture_default_str();
  cmd->callback([run, o] { *run = [o](const CommandIo& io) { return Run(*o, io); }; });
}

}  // namespace proca
