#include "pipeline/frame_localization.h"

#include <algorithm>
#include <chrono>
#include <iterator>
#include <optional>
#include <string>

#include <spdlog/spdlog.h>

#include "core/elapsed_time.h"
#include "core/input_error.h"
#include "core/json_fields.h"
#include "dataset/image_header.h"
#include "geometry/pose_error.h"
#include "localization/map_candidates.h"
#include "localization/rig_absolute_pose.h"
#include "pipeline/localize_log.h"

namespace proca {

using nlohmann::json;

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

namespace {

struct QueryPose {
  std::optional<Pose> pose;
  std::string status;
};

// A refined pose's uncertainty in its log line: the 6 x 6 covariance
// (row-major, over [theta, c] as pose_covariance.h defines them) and the
// standard deviations a consumer reads.
void SetCovariance(const PoseCovariance& covariance, json* line) {
  json matrix = json::array();
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) matrix.push_back(covariance.matrix(i, j));
  }
  const Eigen::Vector3d position = covariance.PositionStdM();
  (*line)["covariance"] = matrix;
  (*line)["position_std_m"] = {position.x(), position.y(), position.z()};
  (*line)["rotation_std_deg"] = covariance.RotationStdDeg();
  (*line)["residual_sigma_px"] = covariance.residual_sigma_px;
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
    (*seconds)["features"] = SecondsSince(tf);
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
    if (r.status == LocalizationStatus::kRefined && r.covariance) SetCovariance(*r.covariance, line);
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

// Whether a reference camera lies within --prior-radius of the pose's
// centre (PoseAgreesWithPrior says why).
bool NearReference(const MapSpatialIndex& spatial, const Pose& pose, const LocalizeOptions& options) {
  return !spatial.ImagesWithin(pose.Center(), options.prior.radius_m).empty();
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
json LocalizeLine(const QueryItem& q, double time_s, const SequencePrior* sequence, const PositionPrior* given,
                  const MapSpatialIndex* spatial, const ReferenceMap& map, const LocalizeOptions& options,
                  CandidateSource* source, std::vector<Correspondence2d3d>* matches) {
  const auto t0 = std::chrono::steady_clock::now();
  json line = {{"name", q.name}, {"retrieval", options.retrieval}, {"mode", options.mode}, {"top_k", options.top_k}};
  json seconds;
  std::vector<float> scores;
  const bool priors = sequence != nullptr || given != nullptr;
  const std::vector<std::uint32_t> ranked = source->For(q, priors, &scores, &line, &seconds);
  std::optional<PositionPrior> prior = given     ? std::optional<PositionPrior>(*given)
                                       : sequence ? sequence->Predict(time_s)
                                                  : std::nullopt;
  const auto choose = [&](const PositionPrior* p) {
    CandidateChoice c = ChooseCandidates(ranked, scores, p, spatial, options);
    source->Rerank(q, &c, &seconds);
    return c;
  };
  CandidateChoice choice = choose(prior ? &*prior : nullptr);
  json used = "global";
  if (prior) {
    line["prior"] = {{"centre", {prior->centre.x(), prior->centre.y(), prior->centre.z()}},
                     {"radius_m", prior->radius_m},
                     {"from", prior->last_fix},
                     {"constant_velocity", prior->constant_velocity}};
    if (choice.images.empty()) {
      choice = choose(nullptr);  // nothing mapped there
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
    return !prior || PoseAgreesWithPrior(*prior, motion, *r.pose, JsonIntOr(l, "inliers", 0), min_inliers,
                                         NearReference(*spatial, *r.pose, options), options.prior);
  };
  LocalizeOptions with_prior = options;
  if (used == "prior") {
    with_prior.localizer.pose.min_inliers = std::min(min_inliers, options.prior.weak_min_inliers);
  }
  QueryPose result = LocalizeOne(q, choice.images, map, with_prior, &line, &seconds, matches);
  bool accepted = stands(result, line);
  if (!accepted && result.status == "refined") {
    line["rejected"] = "a pose from " + std::to_string(JsonIntOr(line, "inliers", 0)) + " inliers off the prior";
    result = {std::nullopt, "failed"};
    if (options.retrieval != "exhaustive" && !choice.images.empty()) {
      result = {map.images[choice.images.front()].pose, "fallback"};
    }
  }
  if (!accepted && used == "prior" && options.mode == "refine") {
    // Off the prior (a wrong fix, a gap): the query's own top-k, kept if it localizes.
    CandidateChoice global = choose(nullptr);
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
  if (priors) line["candidates_from"] = used;
  json names = json::array();
  for (std::uint32_t c : choice.images) names.push_back(map.images[c].name);
  line["candidates"] = names;
  if (options.retrieval == "index") line["scores"] = choice.scores;
  if (!choice.rerank.empty()) line["rerank"] = choice.rerank;
  line["status"] = result.status;
  if (result.status != "refined") {
    // The uncertainty of a pose that was rejected or retried is not this one's.
    for (const char* key : {"covariance", "position_std_m", "rotation_std_deg", "residual_sigma_px"}) line.erase(key);
  }
  if (result.pose) SetPose(q, *result.pose, &line);
  seconds["total"] = SecondsSince(t0);
  line["seconds"] = seconds;
  return line;
}

// With --rig: the cameras of a frame that did not localize alone,
// localized with the whole frame — GP3P over every camera's
// correspondences, the rig pose refined with all of them, each such
// camera's pose from the rig's (status "rig"). With one camera's matches
// alone this puts the other camera where the rig says it is. Only the
// `scored` members' lines change (the others are the frame's cameras
// brought in to help, and `extra_seconds` their cost); a rig pose off the
// map or, with a sequence, one that disagrees with its prior is not used.
void LocalizeFrameAsRig(const std::vector<const QueryItem*>& frame, const std::vector<bool>& scored,
                        const QueryRig& rig, double time_s, const SequencePrior* sequence,
                        const MapSpatialIndex& spatial, const LocalizeOptions& options,
                        const std::vector<std::vector<Correspondence2d3d>>& matches, double extra_seconds,
                        std::vector<json>* lines) {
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
  const double seconds = SecondsSince(t0) + extra_seconds;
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
    const bool near_reference = NearReference(spatial, pose, options);
    if (!near_reference && !prior) {
      line["rig"]["rejected"] = "off the map";
      continue;
    }
    if (prior && !PoseAgreesWithPrior(*prior, sequence->PredictPose(frame[k]->camera_key, time_s), pose,
                                      static_cast<int>(r.inliers.size()), options.localizer.pose.min_inliers,
                                      near_reference, sequence->options())) {
      line["rig"]["rejected"] = "off the prior";
      continue;
    }
    line["status"] = "rig";
    SetPose(*frame[k], pose, &line);
  }
}

// A refined (or rig) pose of the run becomes a fix of the sequence prior.
void AddFix(const FrameContext& c, const QueryItem& q, double time_s, const json& line) {
  if (c.sequence == nullptr) return;
  const std::optional<Pose> pose = PoseFromJson(line);
  const std::string status = line.value("status", "");
  if (pose && (status == "refined" || status == "rig")) c.sequence->AddFix(q.name, q.camera_key, time_s, *pose);
}

}  // namespace

std::vector<std::pair<const QueryItem*, json>> LocalizeFrame(const std::vector<FrameMember>& frame,
                                                             const FrameContext& c) {
  std::vector<const QueryItem*> fresh;
  std::vector<json> lines;
  std::vector<std::vector<Correspondence2d3d>> matches;
  const auto localize = [&](const QueryItem& q, double time_s) {
    matches.emplace_back();
    const PositionPrior* given = nullptr;
    if (c.given_priors) {
      const auto it = c.given_priors->find(std::filesystem::path(q.name).filename().string());
      if (it != c.given_priors->end()) given = &it->second;
    }
    lines.push_back(LocalizeLine(q, time_s, c.sequence, given, c.spatial, c.map, c.options, &c.candidates,
                                 c.rig ? &matches.back() : nullptr));
  };
  for (const FrameMember& m : frame) {
    if (m.done) {
      AddFix(c, *m.query, m.time_s, *m.done);  // a resumed query still feeds the prior of the ones after it
      continue;
    }
    localize(*m.query, m.time_s);
    fresh.push_back(m.query);
    AddFix(c, *m.query, m.time_s, lines.back());
  }
  bool alone_failed = false;
  for (const json& l : lines) alone_failed |= l["status"] != "refined";
  if (c.rig && alone_failed) {
    // The frame's other cameras — resumed, or not among the selected
    // queries (--query-stride) — are localized to lend their matches.
    const double t = frame.front().time_s;
    std::vector<const QueryItem*> members = fresh;
    std::vector<bool> scored(fresh.size(), true);
    double extra_seconds = 0;
    const auto [from, to] = c.partners->equal_range(t);
    for (auto it = from; it != to; ++it) {
      const QueryItem& partner = *it->second;
      if (std::any_of(fresh.begin(), fresh.end(), [&](const QueryItem* f) { return f->name == partner.name; })) {
        continue;
      }
      localize(partner, t);
      extra_seconds += lines.back()["seconds"].value("total", 0.0);
      members.push_back(&partner);
      scored.push_back(false);
    }
    LocalizeFrameAsRig(members, scored, *c.rig, t, c.sequence, *c.spatial, c.options, matches, extra_seconds, &lines);
    for (std::size_t k = 0; k < fresh.size(); ++k) {
      if (lines[k]["status"] == "rig") AddFix(c, *fresh[k], t, lines[k]);
    }
  }
  std::vector<std::pair<const QueryItem*, json>> out;
  for (std::size_t k = 0; k < fresh.size(); ++k) out.emplace_back(fresh[k], std::move(lines[k]));
  return out;
}

}  // namespace proca
