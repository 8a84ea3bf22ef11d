#include "pipeline/frame_localization.h"

#include <filesystem>
#include <optional>

#include "geometry/pose_error.h"
#include "pipeline/localize_log.h"

namespace proca {

using nlohmann::json;

namespace {

// The query at its time, with its prior from --prior FILE if it has one.
Query QueryOf(const Query& q, double time_s, const FrameContext& c) {
  Query out = q;
  out.time_s = time_s;
  if (c.given_priors) {
    const auto it = c.given_priors->find(std::filesystem::path(q.name).filename().string());
    if (it != c.given_priors->end()) out.prior = it->second;
  }
  return out;
}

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

// A query's result as its log line, with its errors where the truth is known.
json LogLine(const Query& q, const QueryResult& r, const LocalizerConfig& config, const ReferenceMap& map) {
  json line = {{"name", q.name},
               {"retrieval", std::string(NameOf(config.retrieval))},
               {"mode", std::string(NameOf(config.mode))},
               {"top_k", config.top_k}};
  if (r.fine) {
    line["features"] = r.fine->features;
    line["correspondences"] = r.fine->correspondences;
    line["inliers"] = r.fine->inliers;
    line["inlier_ratio"] = r.fine->inlier_ratio;
    line["mean_inlier_error_px"] = r.fine->mean_inlier_error_px;
    json contributing = json::array();
    for (std::uint32_t c : r.fine->contributing) contributing.push_back(map.images[c].name);
    line["contributing"] = contributing;
  }
  if (r.covariance) SetCovariance(*r.covariance, &line);
  if (!r.message.empty()) line["message"] = r.message;
  if (!r.rejected.empty()) line["rejected"] = r.rejected;
  if (r.prior) {
    const PositionPrior& p = *r.prior;
    line["prior"] = {{"centre", {p.centre.x(), p.centre.y(), p.centre.z()}},
                     {"radius_m", p.radius_m},
                     {"from", p.last_fix},
                     {"constant_velocity", p.constant_velocity}};
  }
  if (r.candidates_from) line["candidates_from"] = std::string(NameOf(*r.candidates_from));
  json names = json::array(), scores = json::array(), shifts = json::array();
  for (const Candidate& c : r.candidates) {
    names.push_back(map.images[c.image].name);
    if (c.score) scores.push_back(*c.score);
    shifts.push_back(c.shift ? json{{"correlation", c.shift->correlation}, {"shift", c.shift->shift}} : json(nullptr));
  }
  line["candidates"] = names;
  if (config.retrieval == CandidateRetrieval::kIndex) line["scores"] = scores;
  if (r.reranked) line["rerank"] = shifts;
  line["status"] = std::string(NameOf(r.status));
  if (r.pose) {
    line["pose"] = PoseJson(*r.pose);
    if (q.truth) {
      const PoseError e = ComputePoseError(*r.pose, *q.truth);
      line["position_error_m"] = e.position_m;
      line["rotation_error_deg"] = e.rotation_deg;
    }
  }
  if (r.rig) {
    json rig = {{"correspondences", r.rig->correspondences}};
    if (r.rig->success) {
      rig["inliers"] = r.rig->inliers;
      rig["inliers_per_camera"] = r.rig->inliers_per_camera;
    } else {
      rig["message"] = r.rig->message;
    }
    if (!r.rig->rejected.empty()) rig["rejected"] = r.rig->rejected;
    line["rig"] = rig;
  }
  json seconds = json::object();
  const StageSeconds& s = r.seconds;
  for (const auto& [stage, t] : {std::pair{"retrieval", s.retrieval}, std::pair{"features", s.features},
                                 std::pair{"matching", s.matching}, std::pair{"ransac", s.ransac},
                                 std::pair{"refine", s.refine}, std::pair{"rig", s.rig}}) {
    if (t) seconds[stage] = *t;
  }
  seconds["total"] = s.total;
  line["seconds"] = seconds;
  return line;
}

}  // namespace

std::vector<std::pair<const Query*, json>> LocalizeFrame(const std::vector<FrameMember>& frame,
                                                             const FrameContext& c) {
  std::vector<Query> cameras, helpers;
  std::vector<std::optional<KnownResult>> known;
  std::vector<const Query*> fresh;
  for (const FrameMember& m : frame) {
    cameras.push_back(QueryOf(*m.query, m.time_s, c));
    if (m.done) {
      const std::optional<QueryStatus> status = QueryStatusNamed(m.done->value("status", ""));
      known.push_back(KnownResult{status.value_or(QueryStatus::kFailed), PoseFromJson(*m.done)});
    } else {
      known.emplace_back();
      fresh.push_back(m.query);
    }
  }
  if (c.partners != nullptr && !frame.empty()) {
    // The frame's other cameras — resumed, or not among the selected
    // queries (--query-stride) — lend their matches where one fails alone.
    const double t = frame.front().time_s;
    const auto [from, to] = c.partners->equal_range(t);
    for (auto it = from; it != to; ++it) helpers.push_back(QueryOf(*it->second, t, c));
  }
  const std::vector<QueryResult> results = c.sequence ? c.sequence->LocalizeFrame(cameras, helpers, known)
                                                      : c.localizer->LocalizeFrame(cameras, helpers, known);
  const LocalizerConfig& config = c.sequence ? c.sequence->localizer().config() : c.localizer->config();
  std::vector<std::pair<const Query*, json>> out;
  for (std::size_t k = 0; k < fresh.size(); ++k) out.emplace_back(fresh[k], LogLine(*fresh[k], results[k], config, c.map));
  return out;
}

}  // namespace proca
