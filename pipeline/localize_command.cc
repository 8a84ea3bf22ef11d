// proca localize: queries against a reference map, coarse to fine. The
// candidates come from a retrieval index (`proca index`), from an oracle
// (ground truth, for diagnosis) or are every reference image (small maps);
// with --sequence, a traversal's queries go in time order and each one's
// candidates are narrowed to where the earlier ones put the vehicle. Each
// query is one JSONL line, so an interrupted run resumes where it stopped;
// the submission file is written at the end.
#include <algorithm>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "core/input_error.h"
#include "core/output_lock.h"
#include "core/statistics.h"
#include "core/text_io.h"
#include "dataset/cmu_dataset.h"
#include "dataset/pose_list_io.h"
#include "dataset/retrieval_pairs_io.h"
#include "eval/accuracy_table.h"
#include "geometry/geodetic.h"
#include "geometry/pose_error.h"
#include "localization/pose_covariance.h"
#include "localization/position_priors.h"
#include "localization/query_rig.h"
#include "localization/sequence_prior.h"
#include "mapping/map_builder.h"
#include "pipeline/commands.h"
#include "pipeline/descriptor_cli.h"
#include "pipeline/frame_localization.h"
#include "pipeline/localize_log.h"
#include "pipeline/localize_options.h"
#include "pipeline/option_checks.h"
#include "pipeline/progress_bar.h"
#include "pipeline/query_options.h"
#include "pipeline/query_shard.h"
#include "pipeline/query_subset.h"
#include "pipeline/path_options.h"
#include "proca/localizer.h"
#include "proca/retriever.h"
#include "retrieval/retrieval_index.h"

namespace proca {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Everything a query's result depends on besides the query: the map, where
// the candidates come from, and every feature, matching and pose option
// (threads excepted: results do not depend on them). A resumed run must
// agree on all of it, or one submission would mix two runs. With a rig,
// its cameras' poses.
json ResultSettings(const LocalizeOptions& options, const ReferenceMap& map, const QueryRig* rig) {
  json s = {{"map", MapFingerprint(map)},
            {"retrieval", std::string(NameOf(options.retrieval))},
            {"mode", std::string(NameOf(options.mode))},
            {"top_k", options.top_k},
            {"same_camera", options.same_camera}};
  if (options.rerank.k > 0) s["rerank"] = {{"k", options.rerank.k}, {"radius_m", options.rerank.radius_m}};
  if (options.sequence) {
    s["sequence"] = {{"radius_m", options.prior.radius_m},
                     {"growth_m_per_s", options.prior.growth_m_per_s},
                     {"max_speed_m_per_s", options.prior.max_speed_m_per_s},
                     {"max_gap_s", options.prior.max_gap_s},
                     {"weak_min_inliers", options.prior.weak_min_inliers},
                     {"max_rotation_deg", options.prior.max_rotation_deg}};
  }
  if (options.retrieval == CandidateRetrieval::kIndex) s["index"] = std::to_string(FolderFingerprint(options.index));
  if (options.retrieval == CandidateRetrieval::kPairs) s["pairs"] = std::to_string(FileFingerprint(options.pairs));
  if (!options.prior_file.empty()) {
    s["priors"] = {{"file", std::to_string(FileFingerprint(options.prior_file))},
                   {"wgs84", options.prior_wgs84},
                   {"radius_m", options.prior.radius_m},
                   {"weak_min_inliers", options.prior.weak_min_inliers}};
  }
  if (options.retrieval == CandidateRetrieval::kOracle) s["oracle_max_angle_deg"] = options.oracle_max_angle_deg;
  if (options.mode == PoseMode::kRefine) {
    const AbsolutePoseOptions& p = options.localizer.pose;
    s["sift"] = {{"max_features", options.sift.max_features},
                 {"contrast_threshold", options.sift.contrast_threshold},
                 {"edge_threshold", options.sift.edge_threshold}};
    s["matching"] = {{"ratio", options.localizer.matching.ratio},
                     {"mutual", options.localizer.matching.mutual},
                     {"max_distance", options.localizer.matching.max_distance}};
    s["pose"] = {{"max_error_px", p.max_error_px},
                 {"tight_error_px", p.tight_error_px},
                 {"max_iterations", p.max_iterations},
                 {"confidence", p.confidence},
                 {"min_inliers", p.min_inliers},
                 {"seed", p.seed},
                 {"refine", p.refine},
                 {"loss", p.refinement.loss == RobustLoss::kCauchy ? "cauchy" : "huber"},
                 {"loss_scale_px", p.refinement.loss_scale_px},
                 {"refine_iterations", p.refinement.max_iterations}};
  }
  if (rig != nullptr) {
    json cameras = json::object();
    for (const auto& [key, pose] : rig->cam_from_rig) cameras[key] = PoseJson(pose);
    s["rig"] = cameras;
    s["off_map_m"] = options.prior.radius_m;
  }
  return s;
}

// The queries the options select (a dataset slice or a list, every
// --query-stride-th, the first --limit), checked against what the chosen
// retrieval needs.
std::vector<Query> SelectQueries(const LocalizeOptions& options) {
  std::vector<Query> queries =
      ReadQuerySource(options.dataset, options.slice, options.queries, options.query_images, options.truth);
  KeepEveryNth(queries, options.query_stride);
  if (options.limit > 0 && queries.size() > options.limit) {
    queries.erase(queries.begin() + static_cast<std::ptrdiff_t>(options.limit), queries.end());
  }
  if (options.retrieval == CandidateRetrieval::kOracle) {
    for (const Query& q : queries) {
      if (!q.truth) throw InputError("--retrieval oracle needs the ground truth of query " + q.name);
    }
  }
  return queries;
}

// Each query's time in seconds, from its CMU name (img_N_cK_<us>us.jpg):
// what --sequence and --rig order and group the queries by.
std::vector<double> QueryTimes(const std::vector<Query>& queries) {
  std::vector<double> times(queries.size(), 0.0);
  for (std::size_t i = 0; i < queries.size(); ++i) {
    try {
      times[i] = 1e-6 * static_cast<double>(ParseCmuImageName(queries[i].name).timestamp_us);
    } catch (const InputError&) {
      throw InputError("--sequence and --rig order the queries by the time in CMU names "
                       "(img_N_cK_<microseconds>us.jpg); " + queries[i].name + " has none");
    }
  }
  return times;
}

// The order the queries are localized in: as selected or, with --sequence
// or --rig, by time (the cameras of one frame together), so that every
// query's prior comes from the ones before it. `times` gets each query's
// time in seconds.
std::vector<std::size_t> LocalizationOrder(const std::vector<Query>& queries, bool sequence,
                                           std::vector<double>* times) {
  std::vector<std::size_t> order(queries.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  times->assign(queries.size(), 0.0);
  if (!sequence) return order;
  *times = QueryTimes(queries);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::tie((*times)[a], queries[a].camera_key) < std::tie((*times)[b], queries[b].camera_key);
  });
  return order;
}

// What --shard keeps whole: a rig's frames, a sequence's stretches (a
// query's prior comes only from its own stretch), else single queries.
ShardUnit ShardUnitOf(const LocalizeOptions& options) {
  if (options.sequence) return ShardUnit::kStretch;
  return options.UsesRig() ? ShardUnit::kFrame : ShardUnit::kQuery;
}

// The part of `selection` (named `names`) that --shard gives this run
// (query_shard.h); the places of its queries in the selection in
// `positions`.
std::vector<Query> KeepShard(const LocalizeOptions& options, const std::vector<Query>& selection,
                                 const std::vector<std::string>& names, std::vector<std::size_t>* positions) {
  const ShardUnit unit = ShardUnitOf(options);
  *positions = ShardPositions(names, unit == ShardUnit::kQuery ? std::vector<double>() : QueryTimes(selection), unit,
                              options.prior.max_gap_s, options.shard);
  std::vector<Query> kept = ItemsAt(selection, *positions);
  spdlog::info("localize: shard {}: {} of the {} selected queries (dealt out by {})", options.shard.ToString(),
               kept.size(), selection.size(), ShardUnitName(unit));
  return kept;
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

// Whether the refined poses' covariances are calibrated: the shares of the
// queries with ground truth whose true pose lies within the 1, 2 and 3
// sigma ellipsoids of the centre (chi^2 with 3 degrees of freedom) and of
// the whole pose (6), beside the shares a calibrated covariance gives.
json CovarianceCalibration(const std::vector<Query>& queries, const std::map<std::string, json>& done) {
  std::vector<double> position, pose;
  for (const Query& q : queries) {
    const json& j = done.at(q.name);
    const std::optional<Pose> estimate = PoseFromJson(j);
    if (!q.truth || !estimate || !j.contains("covariance") || j["covariance"].size() != 36) continue;
    PoseCovariance covariance;
    for (int k = 0; k < 36; ++k) covariance.matrix(k / 6, k % 6) = j["covariance"][k].get<double>();
    const Eigen::Matrix<double, 6, 1> d = PoseDifference(*estimate, *q.truth);
    const std::optional<double> p3 = MahalanobisSquared(covariance, d, true);
    const std::optional<double> p6 = MahalanobisSquared(covariance, d, false);
    if (p3 && p6) {
      position.push_back(*p3);
      pose.push_back(*p6);
    }
  }
  const auto shares = [](const std::vector<double>& chi2) {
    json within = json::array();
    for (const double k : {1.0, 2.0, 3.0}) {
      const auto n = std::count_if(chi2.begin(), chi2.end(), [k](double x) { return x <= k * k; });
      within.push_back(chi2.empty() ? 0.0 : static_cast<double>(n) / static_cast<double>(chi2.size()));
    }
    return within;
  };
  return {{"queries", position.size()},
          {"position_within_sigma", shares(position)},
          {"position_expected", {0.1987, 0.7385, 0.9707}},
          {"pose_within_sigma", shares(pose)},
          {"pose_expected", {0.0144, 0.3233, 0.8264}}};
}

// One row per query for tools that need more than the submission: its
// status (a fallback is a copied top-1 pose, not a refined one), pose,
// uncertainty, inliers and, for a geo-tagged map, its place on the globe
// (geodetic.h). Empty fields where a query has none.
std::string PoseTableText(const std::vector<Query>& queries, const std::map<std::string, json>& done,
                          const std::optional<GeodeticPoint>& enu_origin) {
  std::optional<LocalEnuFrame> enu;
  if (enu_origin) enu.emplace(*enu_origin);
  std::ostringstream csv;
  csv << std::setprecision(12);
  csv << "name,status,qw,qx,qy,qz,tx,ty,tz,position_std_x_m,position_std_y_m,position_std_z_m,rotation_std_deg,"
         "inliers,latitude_deg,longitude_deg,height_m,heading_deg,pitch_deg,roll_deg\n";
  // A name with a comma or a quote is quoted, its quotes doubled (RFC 4180).
  const auto field = [](const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string quoted = "\"";
    for (const char c : s) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
    return quoted + "\"";
  };
  for (const Query& q : queries) {
    const json& j = done.at(q.name);
    csv << field(q.name) << ',' << j.value("status", "");
    const std::optional<Pose> pose = PoseFromJson(j);
    if (pose) {
      const Eigen::Quaterniond& r = pose->Quaternion();
      const Eigen::Vector3d& t = pose->Translation();
      csv << ',' << r.w() << ',' << r.x() << ',' << r.y() << ',' << r.z() << ',' << t.x() << ',' << t.y() << ','
          << t.z();
    } else {
      csv << ",,,,,,,";
    }
    if (j.contains("position_std_m")) {
      for (const json& s : j["position_std_m"]) csv << ',' << s.get<double>();
      csv << ',' << j["rotation_std_deg"].get<double>();
    } else {
      csv << ",,,,";
    }
    csv << ',';
    if (j.contains("inliers")) csv << j["inliers"].get<int>();
    if (pose && enu) {
      const GeodeticPose g = GeodeticPoseOf(*enu, *pose);
      csv << ',' << g.position.latitude_deg << ',' << g.position.longitude_deg << ',' << g.position.altitude_m << ','
          << g.heading_deg << ',' << g.pitch_deg << ',' << g.roll_deg;
    } else {
      csv << ",,,,,,";
    }
    csv << '\n';
  }
  return csv.str();
}

// The submission (in query order; queries without a pose are left out, the
// benchmark counts them as failures), the report, and the printed summary
// with the accuracy where the queries have ground truth.
// The files go into `files` (written together by the caller); returns the
// line to print once they are.
std::string Summarize(const LocalizeOptions& options, const std::vector<Query>& queries,
                      const std::map<std::string, json>& done, const fs::path& store,
                      const std::optional<GeodeticPoint>& enu_origin, const CommandIo& io, AtomicFileSet* files) {
  std::vector<NamedPose> poses;
  std::map<std::string, int> status_counts;
  std::map<std::string, std::vector<double>> stage_seconds;
  std::vector<GroupedOutcome> outcomes;
  bool any_truth = false;
  for (const Query& q : queries) {
    const json& j = done.at(q.name);
    ++status_counts[j["status"].get<std::string>()];
    const std::optional<Pose> pose = PoseFromJson(j);
    if (pose && !(options.no_fallback && j["status"] == "fallback")) poses.push_back({q.name, *pose});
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
  files->Add(options.out, SubmissionText(options.out, poses));
  const fs::path table = options.out.string() + ".poses.csv";
  files->Add(table, PoseTableText(queries, done, enu_origin));

  json report = {{"queries", queries.size()}, {"map", store.string()},  {"retrieval", std::string(NameOf(options.retrieval))},
                 {"mode", std::string(NameOf(options.mode))},      {"top_k", options.top_k}, {"status", status_counts}};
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
    const json calibration = CovarianceCalibration(queries, done);
    report["covariance_calibration"] = calibration;
    if (calibration["queries"].get<std::size_t>() > 0) {
      const auto pct = [](const json& v, int k) { return static_cast<int>(100 * v[k].get<double>() + 0.5); };
      const json& p = calibration["position_within_sigma"];
      io.err << "localize: covariance of " << calibration["queries"].get<std::size_t>()
             << " refined poses: true centre within 1/2/3 sigma of " << pct(p, 0) << " / " << pct(p, 1) << " / "
             << pct(p, 2) << " % (calibrated: 20 / 74 / 97 %)\n";
    }
  }
  if (!options.report.empty()) files->Add(options.report, report.dump(2) + "\n");
  return "wrote " + std::to_string(poses.size()) + " poses to " + options.out.string() + " (per query: " +
         table.string() + ")\n";
}

// What a query's result depends on besides the settings: its image's bytes
// and its camera. A log line recorded with other inputs is stale.
std::string QueryInputFingerprint(const Query& q) {
  std::string camera = std::string(CameraModelName(q.camera.model())) + " " + std::to_string(q.camera.width()) + " " +
                       std::to_string(q.camera.height());
  for (const double p : q.camera.params()) camera += " " + FormatDouble(p);
  const std::uint64_t h = Fnv1a64(camera.data(), camera.size(), FileFingerprint(q.image));
  return std::to_string(h);
}

// Drops from `done` the lines a resumed run must not serve: a query whose
// inputs changed (or whose line records none), with --rig its whole frame,
// with --sequence every query after it in time (their priors came from
// it). Returns how many of the selected queries were dropped.
std::size_t DropStaleLines(const std::vector<Query>& queries, const std::vector<std::string>& inputs,
                           const std::vector<std::size_t>& order, const std::vector<double>& times, bool sequence,
                           bool rig, std::map<std::string, json>* done) {
  std::vector<bool> stale(queries.size(), false);
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const auto it = done->find(queries[i].name);
    if (it == done->end()) continue;
    const json& line = it->second;
    stale[i] = !(line.contains("input") && line["input"].is_string() && line["input"].get<std::string>() == inputs[i]);
  }
  bool after_stale = false;
  for (const std::vector<std::size_t>& frame : Frames(order, times, rig)) {
    bool any = after_stale;
    for (const std::size_t i : frame) any = any || stale[i];
    if (!any) continue;
    for (const std::size_t i : frame) stale[i] = done->count(queries[i].name) > 0;
    if (sequence) after_stale = true;
  }
  std::size_t dropped = 0;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    if (stale[i]) dropped += done->erase(queries[i].name);
  }
  return dropped;
}

// Option combinations that mean nothing, refused before any work.
void CheckOptionCombinations(const LocalizeOptions& options) {
  if (options.map.empty() || options.out.empty()) throw InputError("give --map MAP and --out POSES");
  if (options.retrieval == CandidateRetrieval::kIndex && options.index.empty()) {
    throw InputError("--retrieval index needs --index INDEX");
  }
  if (options.retrieval == CandidateRetrieval::kPairs && options.pairs.empty()) {
    throw InputError("--retrieval pairs needs --pairs FILE");
  }
  if (!options.pairs.empty() && options.retrieval != CandidateRetrieval::kPairs) {
    throw InputError("--pairs FILE is the candidates of --retrieval pairs");
  }
  if (options.same_camera && options.dataset.empty()) {
    throw InputError("--same-camera needs CMU camera ids from --dataset names; a query list has none");
  }
  LocalizerConfig config = LocalizerConfigOf(options);
  if (options.UsesRig()) config.rig.emplace();  // loaded later; only its presence is checked here
  CheckLocalizerConfig(config);
  if (options.prior_wgs84 && options.prior_file.empty()) throw InputError("--prior-wgs84 needs --prior FILE");
}

// With --retrieval pairs, each query's candidates from the pairs file.
// A name there is a query's or a map image's as proca names it, or a path
// whose last part is one (hloc's names are relative to its image folder:
// `query/NAME`, `db/NAME`). Returns how many queries have pairs.
std::size_t AttachPairs(const std::filesystem::path& file, const ReferenceMap& map,
                        const std::map<std::string, std::vector<ListedReference>>& pairs, std::vector<Query>* queries) {
  std::map<std::string, std::string> image_of_file;  // a map image's file name -> its name
  std::set<std::string> names, ambiguous;
  for (const MapImage& im : map.images) {
    names.insert(im.name);
    const std::string f = fs::path(im.name).filename().string();
    if (!image_of_file.emplace(f, im.name).second) ambiguous.insert(f);
  }
  std::map<std::string, const std::vector<ListedReference>*> by_query;
  for (const auto& [query, references] : pairs) {
    by_query.emplace(query, &references);
    by_query.emplace(fs::path(query).filename().string(), &references);
  }
  std::size_t attached = 0;
  for (Query& q : *queries) {
    auto it = by_query.find(q.name);
    if (it == by_query.end()) it = by_query.find(fs::path(q.name).filename().string());
    if (it == by_query.end()) continue;
    ++attached;
    q.candidates.clear();
    for (const ListedReference& r : *it->second) {
      if (names.count(r.name)) {
        q.candidates.push_back(r.name);
        continue;
      }
      const std::string f = fs::path(r.name).filename().string();
      const auto image = image_of_file.find(f);
      if (image == image_of_file.end() || ambiguous.count(f)) {
        throw InputError::AtLine(file.string(), r.line,
                                 "reference " + r.name + " is not an image of the map" +
                                     (ambiguous.count(f) ? " (several map images are named " + f + ")" : ""));
      }
      q.candidates.push_back(image->second);
    }
  }
  return attached;
}

// The rig of --rig: from --rig-file, or measured on the map.
QueryRig LoadRig(const LocalizeOptions& options, const ReferenceMap& map) {
  QueryRig rig = options.rig_file.empty() ? MeasureRig(map) : ReadRigFile(options.rig_file);
  std::string cameras;
  for (const auto& [key, pose] : rig.cam_from_rig) cameras += (cameras.empty() ? "" : ", ") + key;
  spdlog::info("localize: rig of {} ({})", cameras,
               rig.frames_measured > 0 ? "measured on " + std::to_string(rig.frames_measured) + " map frames"
                                       : options.rig_file.string());
  return rig;
}

// Every query of the slice or list of a rig camera by its time, whatever
// --query-stride and --limit select: the cameras a frame can lend. The
// queries are kept in `all_queries`.
std::multimap<double, const Query*> FramePartners(const LocalizeOptions& options, const QueryRig& rig,
                                                      std::vector<Query>* all_queries) {
  LocalizeOptions every = options;
  every.query_stride = 1;
  every.limit = 0;
  *all_queries = SelectQueries(every);
  std::multimap<double, const Query*> partners;
  for (const Query& q : *all_queries) {
    if (!rig.cam_from_rig.count(q.camera_key)) continue;
    try {
      partners.emplace(1e-6 * static_cast<double>(ParseCmuImageName(q.name).timestamp_us), &q);
    } catch (const InputError&) {
      // Without a time it belongs to no frame.
    }
  }
  return partners;
}

int Run(const LocalizeOptions& options, const CommandIo& io) {
  CheckOptionCombinations(options);
  // One run per output: two would append the same queries to one log.
  const OutputLock lock(LockFileBeside(options.out), "the localization " + options.out.string());
  // Two runs appending to one --log would interleave their lines.
  std::optional<OutputLock> log_lock;
  if (!options.log.empty()) log_lock.emplace(LockFileBeside(options.log), "the query log " + options.log.string());
  const std::vector<Query> selection = SelectQueries(options);
  const std::vector<std::string> selection_names =
      options.shard.IsWhole() ? std::vector<std::string>() : NamesOf(selection);
  std::vector<std::size_t> shard_positions;
  std::vector<Query> queries =
      options.shard.IsWhole() ? selection : KeepShard(options, selection, selection_names, &shard_positions);
  std::vector<double> times;
  const std::vector<std::size_t> order = LocalizationOrder(queries, options.sequence || options.UsesRig(), &times);
  const fs::path store = MapStoreOf(options.map);
  const ReferenceMap map = LoadReferenceMap(store);
  LocalizerConfig config = LocalizerConfigOf(options);
  std::optional<Retriever> retriever;
  if (options.retrieval == CandidateRetrieval::kIndex) {
    retriever = Retriever::Load(options.index);
    if (options.rerank.k > 0 && retriever->CanRerank()) retriever->SetReferenceImages(MapImageDir(options.map));
  }
  std::optional<QueryRig> rig;
  if (options.UsesRig()) rig = config.rig = LoadRig(options, map);
  // One or the other: a traversal's prior lives in the sequence's. Made
  // here, before any file is written, so that a config they refuse fails first.
  std::optional<Localizer> localizer;
  std::optional<SequenceLocalizer> sequence;
  if (options.sequence) {
    sequence.emplace(map, retriever ? &*retriever : nullptr, config);
  } else {
    localizer.emplace(map, retriever ? &*retriever : nullptr, config);
  }
  if (options.rerank.k > 0) {
    spdlog::info("localize: re-ranking the top {} within {} m by aligned place maps, {}", options.rerank.k,
                 options.rerank.radius_m,
                 retriever->KeepsRerankMaps()
                     ? "the references' read from the index"
                     : "each reference's computed from its image when first a candidate (proca index --rerank-maps "
                       "keeps them)");
  }
  spdlog::info("localize: {} queries against {} ({} images, {} points), retrieval {}, mode {}", queries.size(),
               store.string(), map.images.size(), map.points.size(), NameOf(options.retrieval),
               NameOf(options.mode));

  const fs::path log_path = options.log.empty() ? fs::path(options.out.string() + ".jsonl") : options.log;
  // Appended to in place: a symlink planted there would be followed out of --out.
  if (fs::is_symlink(log_path)) throw InputError::InFile(log_path.string(), "is a symlink; give the log a file's name");
  std::map<std::string, json> done = ResumeLog(log_path);
  std::size_t resumed = 0;
  for (const Query& q : queries) resumed += done.count(q.name);
  for (const fs::path& f : {log_path, options.out}) {
    if (f.has_parent_path()) fs::create_directories(f.parent_path());
  }
  std::vector<Query> all_queries;
  std::multimap<double, const Query*> frame_partners;
  if (rig) frame_partners = FramePartners(options, *rig, &all_queries);
  if (options.retrieval == CandidateRetrieval::kPairs) {
    const auto pairs = ReadRetrievalPairs(options.pairs);
    const std::size_t with_pairs = AttachPairs(options.pairs, map, pairs, &queries);
    AttachPairs(options.pairs, map, pairs, &all_queries);
    spdlog::info("localize: candidates from {} for {} of {} queries", options.pairs.string(), with_pairs,
                 queries.size());
  }
  std::optional<std::map<std::string, PositionPrior>> given_priors;
  if (!options.prior_file.empty()) {
    given_priors = ReadPositionPriors(options.prior_file, options.prior.radius_m, options.prior_wgs84, map.enu_origin);
    std::size_t covered = 0;
    for (const Query& q : queries) covered += given_priors->count(fs::path(q.name).filename().string());
    spdlog::info("localize: position priors for {} of {} queries from {}", covered, queries.size(),
                 options.prior_file.string());
  }
  json settings = ResultSettings(options, map, rig ? &*rig : nullptr);
  // With --sequence a query's prior comes from the queries before it in the
  // selection: a log of another selection would serve other priors' poses.
  if (options.sequence) settings["selection"] = std::to_string(SelectionFingerprint(NamesOf(selection)));
  json logged_settings = settings;
  if (!options.shard.IsWhole()) logged_settings["shard"] = options.shard.ToString();
  CheckResumeSettings(log_path, !done.empty(), logged_settings);
  std::vector<std::string> inputs(queries.size());
  for (std::size_t i = 0; i < queries.size(); ++i) inputs[i] = QueryInputFingerprint(queries[i]);
  const std::size_t stale = DropStaleLines(queries, inputs, order, times, options.sequence, rig.has_value(), &done);
  resumed -= std::min(resumed, stale);
  if (stale > 0) spdlog::info("localize: {} queries done earlier are localized again: their inputs changed", stale);
  if (resumed > 0) spdlog::info("localize: resuming, {} queries done earlier", resumed);
  std::ofstream log(log_path, std::ios::app);
  if (!log) throw InputError::InFile(log_path.string(), "cannot write the query log");

  const FrameContext context{map, localizer ? &*localizer : nullptr, sequence ? &*sequence : nullptr,
                             rig ? &frame_partners : nullptr, given_priors ? &*given_priors : nullptr};
  ProgressBar bar(io.err, "localize", "queries", io.interactive);
  std::size_t finished = 0;
  for (const std::vector<std::size_t>& frame : Frames(order, times, rig.has_value())) {
    std::vector<FrameMember> members;
    for (const std::size_t i : frame) {
      const auto it = done.find(queries[i].name);
      members.push_back({&queries[i], times[i], it == done.end() ? nullptr : &it->second});
    }
    // A frame's lines together, once the rig has had its say.
    for (auto& [q, line] : LocalizeFrame(members, context)) {
      line["input"] = inputs[static_cast<std::size_t>(q - queries.data())];
      log << line.dump() << '\n';
      done[q->name] = std::move(line);
    }
    log << std::flush;
    if (!log) throw InputError::InFile(log_path.string(), "cannot write the query log");
    finished += frame.size();
    bar.Update(finished, queries.size());
  }
  bar.Finish();
  log.close();
  // The submission, its table, the report and a part's record: all or none.
  AtomicFileSet files;
  const std::string wrote = Summarize(options, queries, done, store, map.enu_origin, io, &files);
  if (!options.shard.IsWhole()) {
    ShardRecord record = MakeShardRecord("localize", options.shard, ShardUnitOf(options), selection_names,
                                         shard_positions, settings);
    record.log = fs::absolute(log_path);
    record.log_fingerprint = FileFingerprint(log_path);
    record.no_fallback = options.no_fallback;
    files.Add(ShardRecordPath(options.out), ShardRecordText(record));
  }
  files.Commit();
  io.out << wrote;
  return 0;
}

}  // namespace

void AddLocalizeCommand(CLI::App& app, CommandAction* run) {
  auto options = std::make_shared<LocalizeOptions>();
  CLI::App* cmd = app.add_subcommand("localize",
                                     "Localize query images against a reference map, coarse-to-fine: candidates, "
                                     "2D-3D matching, RANSAC PnP, refinement");
  ReadsMap(cmd->add_option("--map", options->map, "Map folder (or its map.proca)"))->required();
  AddQuerySourceOptions(cmd, &options->dataset, &options->slice, &options->queries, &options->query_images);
  Reads(cmd->add_option("--truth", options->truth, "Ground truth for --queries, 'name qw qx qy qz tx ty tz'"));
  cmd->add_option("--retrieval", options->retrieval_name,
                  "Candidates: index (top-k of --index), oracle (from ground truth), exhaustive (all) or pairs "
                  "(top-k of --pairs)")
      ->capture_default_str()
      ->check(CLI::IsMember(CandidateRetrievalNames()));
  Reads(cmd->add_option("--index", options->index, "Retrieval index (from proca index) for --retrieval index"));
  Reads(cmd->add_option("--pairs", options->pairs,
                        "hloc pairs file ('query_name reference_name' per line, best first) for --retrieval pairs"));
  cmd->add_option("--top-k", options->top_k, "Candidates per query")->capture_default_str()->check(AtLeast(1));
  cmd->add_option("--mode", options->mode_name, "refine (2D-3D matching, RANSAC, refinement) or copy (top-1 pose)")
      ->capture_default_str()
      ->check(CLI::IsMember(PoseModeNames()));
  cmd->add_flag("--same-camera", options->same_camera, "Index and oracle: only reference images of the query's camera");
  AddRerankOptions(cmd, &options->rerank);
  cmd->add_flag("--sequence", options->sequence,
                "Queries in time order (CMU names); each one's candidates near where the earlier ones put the vehicle");
  cmd->add_flag("--rig", options->rig,
                "A frame's cameras (CMU names sharing a time) localized together where one fails alone (GP3P)");
  Reads(cmd->add_option("--rig-file", options->rig_file,
                  "Rig: 'camera_id qw qx qy qz tx ty tz' per camera, relative to the rig (default: measured on map)"));
  Reads(cmd->add_option("--prior", options->prior_file,
                  "Position prior per query, 'name x y z [radius_m]' in the map's frame (e.g. GPS): candidates "
                  "within the radius (default --prior-radius) of it"));
  cmd->add_flag("--prior-wgs84", options->prior_wgs84,
                "--prior lines are 'name latitude longitude height [radius_m]' (a geo-referenced map)");
  cmd->add_option("--prior-radius", options->prior.radius_m,
                  "Sequence: prior radius right after a fix (m); --prior: a line's radius when it gives none; "
                  "sequence and rig: a pose farther than this from every reference camera is off the map")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_option("--prior-growth", options->prior.growth_m_per_s,
                  "Sequence: radius growth per second since the fix (m/s)")
      ->capture_default_str()
      ->check(AtLeast(0));
  cmd->add_option("--prior-max-speed", options->prior.max_speed_m_per_s,
                  "Sequence: speed bound when one fix gives no velocity (m/s)")
      ->capture_default_str()
      ->check(AtLeast(0));
  cmd->add_option("--prior-max-gap", options->prior.max_gap_s, "Sequence: fixes older than this are not used (s)")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_option("--prior-min-inliers", options->prior.weak_min_inliers,
                  "Sequence: fewest inliers of a pose that agrees with the motion (up to --min-inliers)")
      ->capture_default_str()
      ->check(AtLeast(3));
  cmd->add_option("--prior-max-turn", options->prior.max_rotation_deg,
                  "Sequence: such a pose turned at most this far from the motion's (deg)")
      ->capture_default_str()
      ->check(Within(0, 180));
  cmd->add_option("--oracle-max-angle", options->oracle_max_angle_deg, "Oracle: max viewing-direction difference (deg)")
      ->capture_default_str()
      ->check(Within(0, 180));
  Writes(cmd->add_option("--out", options->out, "Submission file: name qw qx qy qz tx ty tz"), {".jsonl", ".jsonl.settings.json", ".poses.csv", ".shard.json"})->required();
  cmd->add_flag("--no-fallback", options->no_fallback,
                "Leave fallback poses (the top-1 candidate's, copied where no pose was refined) out of the "
                "submission; OUT.poses.csv marks them either way");
  Writes(cmd->add_option("--log", options->log, "Per-query JSONL log (default: OUT.jsonl); a re-run resumes from it"), {".settings.json"});
  Writes(cmd->add_option("--report", options->report, "JSON report: status counts, median stage times, accuracy"));
  AddQuerySelectionOptions(cmd, &options->limit, &options->query_stride, &options->shard,
                           "whole frames with --rig, whole stretches with --sequence");
  cmd->add_option("--max-features", options->sift.max_features, "SIFT features per query")
      ->capture_default_str()
      ->check(AtLeast(1));
  cmd->add_option("--ransac-px", options->localizer.pose.max_error_px,
                  "RANSAC inlier threshold (px) of the loose pass (see --ransac-tight-px)")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_option("--ransac-tight-px", options->localizer.pose.tight_error_px,
                  "RANSAC inlier threshold (px) of the tight pass: both passes run and the pose with more "
                  "correspondences within this one is kept (0, or not below --ransac-px: the loose pass alone)")
      ->capture_default_str()
      ->check(AtLeast(0.0));
  cmd->add_option("--min-inliers", options->localizer.pose.min_inliers, "Fewer inliers: fallback or failure")
      ->capture_default_str()
      ->check(AtLeast(3));  // a pose needs three points
  cmd->add_option("--ratio", options->localizer.matching.ratio, "Matching ratio test (1: off)")
      ->capture_default_str()
      ->check(Above(0))
      ->check(Within(0, 1));
  cmd->add_option("--threads", options->localizer.threads,
                  "Matching threads")->capture_default_str()->check(AtLeast(1));
  cmd->add_option("--seed", options->localizer.pose.seed, "RANSAC seed")->capture_default_str();
  cmd->callback([run, options] {
    options->retrieval = CandidateRetrievalNamed(options->retrieval_name);
    options->mode = PoseModeNamed(options->mode_name);
    *run = [options](const CommandIo& io) { return Run(*options, io); };
  });
}

}  // namespace proca
