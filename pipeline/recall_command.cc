// proca recall: retrieval Recall@K. Positives are the reference images
// within --max-distance metres and --max-angle degrees of a query's true
// pose (a map and a CMU-layout slice), or within --tolerance frames for
// frame-aligned folders (Nordland style: reference frame k shows the place
// of query frame k).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "core/input_error.h"
#include "core/statistics.h"
#include "core/text_io.h"
#include "dataset/cmu_dataset.h"
#include "eval/figure_images.h"
#include "geometry/pose_error.h"
#include "mapping/map_builder.h"
#include "pipeline/commands.h"
#include "pipeline/descriptor_cli.h"
#include "pipeline/frame_range.h"
#include "pipeline/progress_bar.h"
#include "proca/query_set.h"
#include "pipeline/option_checks.h"
#include "pipeline/path_options.h"
#include "retrieval/place_index.h"
#include "retrieval/retrieval_index.h"
#include "retrieval/view_shift.h"

namespace proca {
namespace {

namespace fs = std::filesystem;

struct RecallOptions {
  fs::path index, map, dataset, reference, queries, report;
  int slice = -1;
  std::vector<int> ks = {1, 5, 10, 20};
  double max_distance_m = 5, max_angle_deg = 30;
  int tolerance = 2;
  std::string frames;  // frame-aligned mode: FIRST:LAST
  fs::path curve;      // PNG of Recall@K over K = 1..kCurveDepth
  bool same_camera = false;
  ShiftRerankOptions rerank;  // proca: --rerank K, --rerank-radius M
  DescriptorOptions descriptor;
  PlaceIndexOptions search;  // frame-aligned mode; an index folder keeps its own
};

// Every ranking goes this deep, so the report's Recall@K curve runs from 1
// to 50 whatever --ks asks.
constexpr int kCurveDepth = 50;

// How deep the searches rank: the largest K asked, or the curve's depth.
int RankingDepth(const RecallOptions& options) {
  return std::max(kCurveDepth, *std::max_element(options.ks.begin(), options.ks.end()));
}

struct QueryRanking {
  std::string group;
  std::vector<std::size_t> ranked;  // reference positions, best first
  std::vector<char> positive;       // per reference position
  // Posed modes: the top-ranked reference's pose against the query's (the
  // paper's "copy" protocol, without a map).
  std::optional<PoseError> top_error;
};

std::vector<fs::path> ImagesIn(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError::InFile(dir.string(), "image folder does not exist");
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (e.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg")) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  if (out.empty()) throw InputError::InFile(dir.string(), "holds no JPEG or PNG images");
  return out;
}

// 1-based rank of the first positive in q's ranking; 0: none ranked.
std::size_t FirstPositiveRank(const QueryRanking& q) {
  for (std::size_t r = 0; r < q.ranked.size(); ++r) {
    if (q.positive[q.ranked[r]]) return r + 1;
  }
  return 0;
}

// Recall@K for K = 1..kCurveDepth per group (queries without any positive
// left out, as in the table), and its chart when --curve is given.
nlohmann::json RecallCurve(const RecallOptions& options, const std::vector<QueryRanking>& rankings,
                           const std::vector<std::string>& groups) {
  std::vector<double> ks;
  for (int k = 1; k <= kCurveDepth; ++k) ks.push_back(k);
  nlohmann::json out = {{"k", ks}, {"groups", nlohmann::json::object()}};
  LineChart chart;
  chart.title = "Recall@K";
  chart.x_label = "K (reference images retrieved)";
  chart.y_label = "% of queries";
  chart.x_min = 1;
  chart.x_max = kCurveDepth;
  chart.x_ticks = {1, 10, 20, 30, 40, 50};
  for (const std::string& g : groups) {
    std::vector<std::size_t> firsts;
    for (const QueryRanking& q : rankings) {
      const bool any = std::find(q.positive.begin(), q.positive.end(), 1) != q.positive.end();
      if ((g == "All" || q.group == g) && any) firsts.push_back(FirstPositiveRank(q));
    }
    if (firsts.empty()) continue;
    std::vector<double> recall;
    for (double k : ks) {
      const auto hits = std::count_if(firsts.begin(), firsts.end(), [k](std::size_t r) { return r > 0 && r <= k; });
      recall.push_back(100.0 * static_cast<double>(hits) / static_cast<double>(firsts.size()));
    }
    out["groups"][g] = recall;
    chart.series.push_back({g, ks, recall});
  }
  if (!options.curve.empty() && !chart.series.empty()) WriteLineChart(chart, options.curve);
  return out;
}

int Report(const RecallOptions& options, const std::vector<QueryRanking>& rankings, const nlohmann::json& extra,
           const CommandIo& io) {
  std::vector<std::string> groups = {"Overcast", "Sunny", "Low Sun", "Cloudy", "Snow"};
  for (const QueryRanking& q : rankings) {
    if (std::find(groups.begin(), groups.end(), q.group) == groups.end()) groups.push_back(q.group);
  }
  // Queries without a condition form one group; the "All" row says it.
  bool only_unlabelled = true;
  for (const QueryRanking& q : rankings) only_unlabelled = only_unlabelled && q.group == "-";
  if (only_unlabelled) groups.erase(std::remove(groups.begin(), groups.end(), "-"), groups.end());
  groups.push_back("All");
  nlohmann::json rows = nlohmann::json::array();
  std::string header = "group | queries";
  for (int k : options.ks) header += " | R@" + std::to_string(k);
  io.out << header << '\n';
  for (const std::string& g : groups) {
    std::size_t n = 0, without = 0;
    std::vector<std::size_t> hits(options.ks.size(), 0);
    for (const QueryRanking& q : rankings) {
      if (g != "All" && q.group != g) continue;
      if (std::find(q.positive.begin(), q.positive.end(), 1) == q.positive.end()) {
        ++without;  // no reference image can be right: left out, as is usual
        continue;
      }
      ++n;
      const std::size_t first = FirstPositiveRank(q);
      for (std::size_t ki = 0; ki < options.ks.size(); ++ki) {
        hits[ki] += first > 0 && first <= static_cast<std::size_t>(options.ks[ki]);
      }
    }
    if (n == 0 && without == 0) continue;
    nlohmann::json recall;
    std::string line = g + " | " + std::to_string(n);
    for (std::size_t ki = 0; ki < options.ks.size(); ++ki) {
      const double r = n ? 100.0 * hits[ki] / n : 0.0;
      recall["R@" + std::to_string(options.ks[ki])] = r;
      char buf[32];
      std::snprintf(buf, sizeof buf, " | %.1f", r);
      line += buf;
    }
    io.out << line << '\n';
    rows.push_back({{"group", g}, {"queries", n}, {"queries_without_positive", without}, {"recall", recall}});
  }
  nlohmann::json report = extra;
  report["rows"] = rows;
  report["recall_curve"] = RecallCurve(options, rankings, groups);
  std::vector<std::optional<PoseError>> top_errors;
  for (const QueryRanking& q : rankings) {
    if (q.top_error) top_errors.push_back(q.top_error);
  }
  if (!top_errors.empty()) {
    const Accuracy copy = ComputeAccuracy(top_errors);
    io.out << "top-1 reference's pose within (0.25 m, 2 deg) / (0.5 m, 5 deg) / (5 m, 10 deg), " << top_errors.size()
           << " queries: " << copy.ToString() << '\n';
    report["top1_pose_within"] = {100 * copy.Fraction(0), 100 * copy.Fraction(1), 100 * copy.Fraction(2)};
  }
  if (!options.report.empty()) WriteFileAtomically(options.report, report.dump(2) + "\n");
  return 0;
}

// Positives of a query among posed reference images: within the distance
// and the viewing angle.
std::vector<char> PositivesOf(const RecallOptions& options, const Pose& truth, const std::vector<Pose>& refs) {
  const double min_cos = std::cos(options.max_angle_deg * M_PI / 180);
  const Eigen::Vector3d axis = truth.Rotation().row(2).transpose();
  std::vector<char> positive(refs.size(), 0);
  for (std::size_t i = 0; i < refs.size(); ++i) {
    const bool near = (refs[i].Center() - truth.Center()).norm() <= options.max_distance_m;
    const bool facing = refs[i].Rotation().row(2).dot(axis.transpose()) >= min_cos;
    positive[i] = near && facing;
  }
  return positive;
}

struct QueryTimes {
  std::vector<double> encode_s, search_s;
};

// Every query of the slice that has ground truth: its positives among the
// references (`ref_poses`, in the order the search numbers them), then
// encoded and searched. Shared by the mapped and the map-less mode.
std::vector<QueryRanking> RankSliceQueries(
    const RecallOptions& options, const std::vector<Pose>& ref_poses, const std::string& label,
    const std::function<std::vector<float>(const fs::path&)>& encode,
    const std::function<std::vector<RetrievalHit>(const std::vector<float>&, int, const std::string&)>& search,
    const CommandIo& io, QueryTimes* times,
    const std::function<void(const fs::path&, std::vector<std::size_t>*)>& rerank = {}) {
  const std::vector<Query> queries = QueriesFromCmuSlice(options.dataset, options.slice);
  const int kmax = RankingDepth(options);
  std::vector<QueryRanking> rankings;
  ProgressBar bar(io.err, label, "queries", io.interactive);
  std::size_t seen = 0;
  for (const Query& q : queries) {
    bar.Update(seen++, queries.size());
    if (!q.truth) continue;
    QueryRanking r;
    r.group = q.condition.empty() ? "-" : q.condition;
    r.positive = PositivesOf(options, *q.truth, ref_poses);
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<float> d = encode(q.image);
    const auto t1 = std::chrono::steady_clock::now();
    for (const RetrievalHit& h : search(d, kmax, options.same_camera ? q.camera_key : "")) {
      r.ranked.push_back(h.reference);
    }
    if (rerank) rerank(q.image, &r.ranked);
    if (!r.ranked.empty()) r.top_error = ComputePoseError(ref_poses[r.ranked.front()], *q.truth);
    times->search_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count());
    times->encode_s.push_back(std::chrono::duration<double>(t1 - t0).count());
    rankings.push_back(std::move(r));
  }
  bar.Update(queries.size(), queries.size());
  bar.Finish();
  if (rankings.empty()) throw InputError("slice " + std::to_string(options.slice) + " has no query ground truth");
  return rankings;
}

// --rerank: a ranking's first candidates re-ordered by the aligned place
// maps (ShiftAlignedOrder); `paths` and `poses` are the references' in
// the order the search numbers them, which is the descriptor's order of
// its references. Empty without --rerank.
std::function<void(const fs::path&, std::vector<std::size_t>*)> ShiftReranking(const RecallOptions& options,
                                                                                const GlobalDescriptor& d,
                                                                                const std::vector<fs::path>& paths,
                                                                                const std::vector<Pose>& poses) {
  if (options.rerank.k <= 0) return {};
  if (!d.MeasuresViewShift()) {
    throw InputError("--rerank needs --retrieval proca (" + d.Method() + " keeps no image layout)");
  }
  return [&options, &d, &paths, &poses](const fs::path& query, std::vector<std::size_t>* ranked) {
    std::vector<ShiftCandidate> images;
    std::vector<Eigen::Vector3d> centres;
    for (std::size_t r = 0; r < ranked->size() && r < static_cast<std::size_t>(options.rerank.k); ++r) {
      const std::size_t row = (*ranked)[r];
      images.push_back({paths[row], static_cast<std::ptrdiff_t>(row)});
      centres.push_back(poses[(*ranked)[r]].Center());
    }
    const std::vector<std::size_t> order = ShiftAlignedOrder(d, query, images, centres, options.rerank);
    const std::vector<std::size_t> first(ranked->begin(), ranked->begin() + order.size());
    for (std::size_t i = 0; i < order.size(); ++i) (*ranked)[i] = first[order[i]];
  };
}

int RunMapped(const RecallOptions& options, const CommandIo& io) {
  const fs::path store = MapStoreOf(options.map);
  const ReferenceMap map = LoadReferenceMap(store);
  const RetrievalIndex index = RetrievalIndex::Load(options.index);
  index.CheckBuiltFor(map, "index " + options.index.string());
  // The map's poses in the index's order.
  std::map<std::string, const Pose*> pose_of;
  for (const MapImage& im : map.images) pose_of[im.name] = &im.pose;
  std::vector<Pose> ref_poses;
  for (const std::string& name : index.names()) ref_poses.push_back(*pose_of.at(name));
  const fs::path images = MapImageDir(options.map);
  std::vector<fs::path> ref_paths;
  for (const std::string& name : index.names()) ref_paths.push_back(images / name);
  QueryTimes t;
  const auto rerank = ShiftReranking(options, index.descriptor(), ref_paths, ref_poses);
  const std::vector<QueryRanking> rankings = RankSliceQueries(
      options, ref_poses, "recall", [&](const fs::path& image) { return index.descriptor().Encode(image); },
      [&](const std::vector<float>& d, int k, const std::string& camera) { return index.Search(d, k, camera); }, io,
      &t, rerank);
  const std::vector<double>& encode_s = t.encode_s;
  const std::vector<double>& search_s = t.search_s;
  const nlohmann::json extra = {{"method", index.method()},
                                {"queries", rankings.size()},
                                {"bytes_per_image", index.BytesPerImage()},
                                {"index_type", NameOf(index.search_options().type)},
                                {"index_bytes_per_image", index.IndexBytesPerImage()},
                                {"median_encode_seconds", Median(encode_s)},
                                {"median_search_seconds", Median(search_s)},
                                {"max_distance_m", options.max_distance_m},
                                {"max_angle_deg", options.max_angle_deg}};
  io.err << "recall: " << index.method() << ", " << rankings.size() << " queries, " << index.BytesPerImage()
         << " bytes per reference image, median encode " << static_cast<int>(Median(encode_s) * 1000 + 0.5)
         << " ms, search " << Median(search_s) * 1000 << " ms per query\n";
  return Report(options, rankings, extra, io);
}

// No map and no index: the slice's reference images and ground-truth poses
// encoded with the descriptor options given, searched in memory. What a
// descriptor retrieves, without building a map first.
int RunPosed(const RecallOptions& options, const CommandIo& io) {
  const CmuDataset data = CmuDataset::Open(options.dataset);
  const std::vector<NamedPose> db = data.DatabasePoses(options.slice);
  std::vector<fs::path> refs;
  std::vector<Pose> ref_poses;
  for (const NamedPose& p : db) {
    refs.push_back(data.Slice(options.slice).DatabaseDir() / p.name);
    ref_poses.push_back(p.pose);
  }
  if (refs.empty()) throw InputError("slice " + std::to_string(options.slice) + " has no reference images");
  std::vector<std::vector<float>> ref_desc;
  ProgressBar bar(io.err, "recall: references", "images", io.interactive);
  DescriptorOptions descriptor = options.descriptor;
  descriptor.proca.rerank_maps = options.rerank.k > 0;  // computed with the codes, not again per candidate
  const std::unique_ptr<GlobalDescriptor> d = TrainGlobalDescriptor(
      descriptor, refs, &ref_desc, [&](std::size_t a, std::size_t n) { bar.Update(a, n); });
  bar.Finish();
  PlaceIndex index(d->Dimension(), options.search);
  for (std::size_t i = 0; i < refs.size(); ++i) index.Add(db[i].name, CameraIdOfImage(db[i].name), ref_desc[i].data());
  index.Finish();
  QueryTimes t;
  const auto rerank = ShiftReranking(options, *d, refs, ref_poses);
  const std::vector<QueryRanking> rankings = RankSliceQueries(
      options, ref_poses, "recall: queries", [&](const fs::path& image) { return d->Encode(image); },
      [&](const std::vector<float>& q, int k, const std::string& camera) { return index.Search(q.data(), k, camera); },
      io, &t, rerank);
  const std::vector<double>& encode_s = t.encode_s;
  io.err << "recall: " << d->Method() << " (no index), " << refs.size() << " references, " << rankings.size()
         << " queries, median encode " << static_cast<int>(Median(encode_s) * 1000 + 0.5) << " ms\n";
  const nlohmann::json extra = {{"method", d->Method()},
                                {"queries", rankings.size()},
                                {"references", refs.size()},
                                {"bytes_per_image", d->Dimension() * sizeof(float)},
                                {"median_encode_seconds", Median(encode_s)},
                                {"max_distance_m", options.max_distance_m},
                                {"max_angle_deg", options.max_angle_deg}};
  return Report(options, rankings, extra, io);
}

int RunAligned(const RecallOptions& options, const CommandIo& io) {
  if (options.rerank.k > 0) throw InputError("--rerank needs posed references (--dataset), not frame-aligned folders");
  // Both folders cut to the same positions: frame k still shows reference k.
  const FrameRange range = options.frames.empty() ? FrameRange{} : FrameRange::Parse(options.frames, "--frames");
  const std::vector<fs::path> refs = range.Apply(ImagesIn(options.reference)),
                              queries = range.Apply(ImagesIn(options.queries));
  if (refs.empty() || queries.empty()) throw InputError("--frames " + options.frames + " leaves no frames");
  std::vector<std::vector<float>> ref_desc;
  ProgressBar bar(io.err, "recall: references", "images", io.interactive);
  const auto t0 = std::chrono::steady_clock::now();
  const std::unique_ptr<GlobalDescriptor> d = TrainGlobalDescriptor(
      options.descriptor, refs, &ref_desc, [&](std::size_t a, std::size_t n) { bar.Update(a, n); });
  bar.Finish();
  const double ref_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  PlaceIndex index(d->Dimension(), options.search);
  for (std::size_t i = 0; i < refs.size(); ++i) index.Add(refs[i].filename().string(), "", ref_desc[i].data());
  index.Finish();
  const int kmax = RankingDepth(options);
  std::vector<QueryRanking> rankings;
  ProgressBar qbar(io.err, "recall: queries", "images", io.interactive);
  const auto t1 = std::chrono::steady_clock::now();
  for (std::size_t qi = 0; qi < queries.size(); ++qi) {
    QueryRanking r;
    r.group = "-";
    r.positive.assign(refs.size(), 0);
    for (std::size_t k = qi >= static_cast<std::size_t>(options.tolerance) ? qi - options.tolerance : 0;
         k <= qi + static_cast<std::size_t>(options.tolerance) && k < refs.size(); ++k) {
      r.positive[k] = 1;
    }
    const std::vector<float> q = d->Encode(queries[qi]);
    for (const RetrievalHit& h : index.Search(q.data(), kmax)) r.ranked.push_back(h.reference);
    rankings.push_back(std::move(r));
    qbar.Update(qi + 1, queries.size());
  }
  qbar.Finish();
  const double q_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  io.err << "recall: " << d->Method() << ", " << refs.size() << " references (" << refs.size() / ref_s
         << " images/s with training), " << queries.size() << " queries (" << queries.size() / q_s
         << " images/s), " << d->Dimension() * sizeof(float) << " bytes per image\n";
  const nlohmann::json extra = {{"method", d->Method()},
                                {"references", refs.size()},
                                {"queries", queries.size()},
                                {"tolerance", options.tolerance},
                                {"bytes_per_image", d->Dimension() * sizeof(float)},
                                {"query_images_per_second", queries.size() / q_s}};
  return Report(options, rankings, extra, io);
}

int Run(const RecallOptions& options, const CommandIo& io) {
  if (options.ks.empty() || *std::min_element(options.ks.begin(), options.ks.end()) <= 0) {
    throw InputError("--ks must be positive");
  }
  if (!options.reference.empty() || !options.queries.empty()) {
    if (options.reference.empty() || options.queries.empty()) {
      throw InputError("frame-aligned recall needs --reference and --queries");
    }
    return RunAligned(options, io);
  }
  if (options.dataset.empty() || options.slice < 0) {
    throw InputError(
        "give --index INDEX --map MAP --dataset DIR --slice N, --dataset DIR --slice N --retrieval M (no index), "
        "or --reference DIR --queries DIR");
  }
  if (options.index.empty() != options.map.empty()) throw InputError("--index and --map go together");
  return options.index.empty() ? RunPosed(options, io) : RunMapped(options, io);
}

}  // namespace

void AddRecallCommand(CLI::App& app, CommandAction* run) {
  auto options = std::make_shared<RecallOptions>();
  CLI::App* cmd = app.add_subcommand("recall", "Retrieval Recall@K against ground-truth positions");
  Reads(cmd->add_option("--index", options->index, "Index folder (from proca index)"));
  ReadsMap(cmd->add_option("--map", options->map, "The map the index was built for"));
  Reads(cmd->add_option("--dataset", options->dataset, "CMU-Seasons layout with the queries (with --slice)"));
  cmd->add_option("--slice", options->slice, "Slice number");
  cmd->add_option("--max-distance", options->max_distance_m,
                  "Positives: within this many metres")->check(Above(0))->capture_default_str();
  cmd->add_option("--max-angle", options->max_angle_deg, "Positives: viewing directions within this angle (deg)")->check(Within(0, 180))
      ->capture_default_str();
  cmd->add_flag("--same-camera", options->same_camera, "Search only reference images of the query's camera");
  Reads(cmd->add_option("--reference", options->reference, "Frame-aligned mode: folder of reference frames"));
  Reads(cmd->add_option("--queries", options->queries,
                  "Frame-aligned mode: folder of query frames (frame k shows reference k)"));
  cmd->add_option("--frames", options->frames,
                  "Frame-aligned mode: FIRST:LAST, only these sorted positions of both folders (e.g. the "
                  "frames held out of proca train --frames)");
  cmd->add_option("--tolerance", options->tolerance, "Frame-aligned mode: positives within this many frames")->check(AtLeast(0))
      ->capture_default_str();
  AddRerankOptions(cmd, &options->rerank);
  cmd->add_option("--ks", options->ks, "Recall@K for these K")->check(AtLeast(1))->capture_default_str()->delimiter(',');
  Writes(cmd->add_option("--report", options->report, "JSON report (with Recall@K for K = 1..50 per group)"));
  Writes(cmd->add_option("--curve", options->curve, "PNG of Recall@K over K = 1..50, a curve per query group"));
  AddDescriptorOptions(cmd, &options->descriptor);
  AddIndexTypeOptions(cmd, &options->search);
  cmd->callback([run, options] { *run = [options](const CommandIo& io) { return Run(*options, io); }; });
}

}  // namespace proca
