// proca eval: pose files scored against a CMU-Seasons layout's ground truth,
// as the paper's three tables with one row per method. Queries missing from
// a pose file count as failures.
#include <algorithm>
#include <cctype>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <utility>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "core/input_error.h"
#include "core/text_io.h"
#include "dataset/cmu_dataset.h"
#include "dataset/pose_list_io.h"
#include "eval/benchmark_tables.h"
#include "eval/error_curves.h"
#include "eval/figure_images.h"
#include "pipeline/commands.h"
#include "pipeline/figures.h"
#include "pipeline/html_report.h"
#include "pipeline/option_checks.h"
#include "pipeline/query_subset.h"
#include "pipeline/path_options.h"

namespace proca {
namespace {

namespace fs = std::filesystem;

struct EvalOptions {
  std::vector<fs::path> poses;
  std::vector<std::string> labels;
  fs::path dataset, out, html, figures;
  std::vector<int> slices;
  int query_stride = 1;
};

struct TruthEntry {
  Pose pose;
  int slice;
};

std::string Cell(const AccuracyRow& r) { return r.accuracy.ToString(); }

const AccuracyRow* Find(const std::vector<AccuracyRow>& rows, const std::string& group) {
  for (const AccuracyRow& r : rows) {
    if (r.group == group) return &r;
  }
  return nullptr;
}

// The ground truth of the selected queries (every --query-stride-th of each
// slice's test list, as localize takes them), by image name.
std::map<std::string, TruthEntry> LoadTruth(const EvalOptions& options) {
  const CmuDataset ds = CmuDataset::Open(options.dataset);
  std::map<std::string, TruthEntry> truth;
  const std::vector<int> slices = options.slices.empty() ? ds.SliceNumbers() : options.slices;
  for (int s : slices) {
    // The subset is taken from the test list, as localize takes it.
    const std::set<std::string> subset = EveryNthName(ds.TestImages(s), options.query_stride);
    const std::vector<NamedPose> poses = ds.QueryPoses(s);
    if (poses.empty() && options.slices.empty()) continue;  // a test slice without ground truth
    std::set<std::string> scored;
    for (const NamedPose& p : poses) {
      if (!subset.count(p.name)) continue;
      scored.insert(p.name);
      if (!truth.emplace(p.name, TruthEntry{p.pose, s}).second) {
        throw InputError("query " + p.name + " has ground truth in two slices");
      }
    }
    // The test list says which queries exist: one without ground truth
    // would silently leave the tables (a camera-poses file missing or cut).
    if (scored.size() < subset.size()) {
      std::string first;
      for (const std::string& q : subset) {
        if (!scored.count(q)) {
          first = q;
          break;
        }
      }
      throw InputError::InFile(ds.Slice(s).CameraPosesDir().string(),
                               std::to_string(subset.size() - scored.size()) + " of the " +
                                   std::to_string(subset.size()) + " queries of slice " + std::to_string(s) +
                                   " have no ground truth (first: " + first +
                                   "); is a query-<date>.txt file missing or cut short?");
    }
  }
  if (truth.empty()) throw InputError::InFile(options.dataset.string(), "has no query ground truth (camera-poses/)");
  return truth;
}

struct Method {
  std::string label;
  BenchmarkTables tables;
  std::size_t submitted = 0, unknown = 0;
  // Every query's error, all of them and by area ("All" first, then the
  // areas that have queries), for the cumulative position curves.
  std::vector<std::pair<std::string, std::vector<std::optional<PoseError>>>> errors;
};

// "All", then every area in the benchmark's order with its queries' errors.
std::vector<std::pair<std::string, std::vector<std::optional<PoseError>>>> ErrorsByArea(
    const std::vector<EvaluatedQuery>& queries) {
  std::vector<std::pair<std::string, std::vector<std::optional<PoseError>>>> out = {{"All", {}}};
  for (const std::string& area : AreaColumns()) out.push_back({area, {}});
  for (const EvaluatedQuery& q : queries) {
    out.front().second.push_back(q.error);
    const std::string area(AreaName(AreaOfSlice(q.slice)));
    for (auto& [name, errors] : out) {
      if (name == area) errors.push_back(q.error);
    }
  }
  out.erase(std::remove_if(out.begin(), out.end(), [](const auto& g) { return g.second.empty(); }), out.end());
  return out;
}

// OUT-curve-<group>.png per group (All and each area), one curve per
// method; returns the figures (file names relative to OUT's folder) and the
// curves' points for OUT.json.
// OUT-curve-<group>.png, the group in lower case.
fs::path CurveFile(const fs::path& out, std::string group) {
  std::transform(group.begin(), group.end(), group.begin(), [](unsigned char c) { return std::tolower(c); });
  return out.string() + "-curve-" + group + ".png";
}

nlohmann::json WriteCurves(const std::vector<Method>& methods, const fs::path& out) {
  const std::vector<double>& thresholds = PositionCurveThresholds();
  nlohmann::json curves = nlohmann::json::array(), figures = nlohmann::json::array();
  // shares[m][group]: computed once, for the JSON and the charts.
  std::vector<std::map<std::string, std::vector<double>>> shares;
  for (const Method& m : methods) {
    shares.emplace_back();
    for (const auto& [group, errors] : m.errors) shares.back()[group] = CumulativePositionShare(errors, thresholds);
    curves.push_back({{"method", m.label}, {"groups", shares.back()}});
  }
  for (const auto& [group, unused] : methods.front().errors) {
    LineChart chart;
    chart.title = "Queries localized within a distance: " + group;
    chart.x_label = "position error (m)";
    chart.y_label = "% of queries";
    chart.log_x = true;
    chart.x_min = thresholds.front();
    chart.x_max = thresholds.back();
    chart.x_ticks = {0.01, 0.1, 1, 10, 100};
    for (const AccuracyThreshold& t : kBenchmarkThresholds) chart.markers.push_back(t.position_m);
    for (std::size_t m = 0; m < methods.size(); ++m) {
      const auto it = shares[m].find(group);
      if (it != shares[m].end()) chart.series.push_back({methods[m].label, thresholds, it->second});
    }
    const fs::path png = CurveFile(out, group);
    WriteLineChart(chart, png);
    figures.push_back({{"file", png.filename().string()},
                       {"caption", "Cumulative position error, " + group +
                                       " (dashed: the benchmark's 0.25, 0.5 and 5 m; rotation not applied)"}});
  }
  return {{"thresholds_m", thresholds}, {"methods", curves}, {"figures", figures}};
}

// Each pose file's tables against the truth; a pose for an image without
// ground truth is ignored (and counted).
std::vector<Method> ScoreMethods(const EvalOptions& options, const std::map<std::string, TruthEntry>& truth) {
  std::vector<Method> methods;
  for (std::size_t i = 0; i < options.poses.size(); ++i) {
    Method m;
    m.label = options.labels.empty() ? options.poses[i].stem().string() : options.labels[i];
    std::map<std::string, Pose> est;
    for (const NamedPose& p : ReadSubmission(options.poses[i])) {
      const std::string bare = fs::path(p.name).filename().string();
      if (truth.count(bare)) {
        est.emplace(bare, p.pose);
      } else {
        ++m.unknown;
      }
    }
    m.submitted = est.size();
    if (m.unknown > 0) {
      spdlog::warn("eval: {}: {} poses for images without ground truth (ignored)", options.poses[i].string(),
                   m.unknown);
    }
    std::vector<EvaluatedQuery> q;
    for (const auto& [name, t] : truth) {
      EvaluatedQuery e{name, t.slice, std::nullopt};
      const auto it = est.find(name);
      if (it != est.end()) e.error = ComputePoseError(it->second, t.pose);
      q.push_back(e);
    }
    m.tables = ComputeBenchmarkTables(q);
    m.errors = ErrorsByArea(q);
    methods.push_back(std::move(m));
  }
  return methods;
}

int Run(const EvalOptions& options, const CommandIo& io) {
  if (options.poses.empty()) throw InputError("give at least one --poses FILE");
  if (!options.html.empty() && options.out.empty()) {
    throw InputError("--html needs --out (the page shows OUT.json's tables)");
  }
  if (!options.labels.empty() && options.labels.size() != options.poses.size()) {
    throw InputError("--label must be given once per --poses (" + std::to_string(options.poses.size()) + ")");
  }
  const std::map<std::string, TruthEntry> truth = LoadTruth(options);
  const std::vector<Method> methods = ScoreMethods(options, truth);

  // Markdown: one table per grouping, methods as rows.
  std::ostringstream md, csv;
  csv << "method,table,group,queries,within_0.25m_2deg,within_0.5m_5deg,within_5m_10deg,median_position_m,"
         "median_rotation_deg\n";
  nlohmann::json json_methods = nlohmann::json::array();
  const std::vector<BenchmarkTableKind>& tables = BenchmarkTableKinds();
  md << "Share of queries (%) within (0.25 m, 2°) / (0.5 m, 5°) / (5 m, 10°); " << truth.size()
     << " queries with ground truth, missing poses count as failures.\n";
  for (const auto& t : tables) {
    md << "\n### " << t.title << "\n\n| method |";
    std::vector<std::string> cols = *t.columns;
    cols.push_back("All");
    for (const std::string& c : cols) md << ' ' << c << " |";
    md << "\n|---|";
    for (std::size_t i = 0; i < cols.size(); ++i) md << "---|";
    md << '\n';
    for (const Method& m : methods) {
      md << "| " << m.label << " |";
      for (const std::string& c : cols) {
        const AccuracyRow* r = Find(m.tables.*t.rows, c);
        md << ' ' << (r ? Cell(*r) : "—") << " |";
        if (r) {
          csv << m.label << ',' << t.title << ',' << c << ',' << r->accuracy.num_queries << ','
              << 100 * r->accuracy.Fraction(0) << ',' << 100 * r->accuracy.Fraction(1) << ','
              << 100 * r->accuracy.Fraction(2) << ',' << r->median_position_m << ',' << r->median_rotation_deg << '\n';
        }
      }
      md << '\n';
    }
  }
  for (const Method& m : methods) {
    nlohmann::json tj;
    for (const auto& t : tables) {
      nlohmann::json rows = nlohmann::json::array();
      for (const AccuracyRow& r : m.tables.*t.rows) {
        rows.push_back({{"group", r.group},
                        {"queries", r.accuracy.num_queries},
                        {"within", {r.accuracy.Fraction(0), r.accuracy.Fraction(1), r.accuracy.Fraction(2)}},
                        {"median_position_m", r.median_position_m},
                        {"median_rotation_deg", r.median_rotation_deg}});
      }
      tj[t.title] = rows;
    }
    json_methods.push_back({{"method", m.label}, {"submitted", m.submitted}, {"ignored", m.unknown}, {"tables", tj}});
  }
  io.out << md.str();
  if (!options.out.empty()) {
    AtomicFileSet tables_out;  // the three tables appear together or not at all
    tables_out.Add(options.out.string() + ".md", md.str());
    tables_out.Add(options.out.string() + ".csv", csv.str());
    nlohmann::json curves;
    try {
      curves = WriteCurves(methods, options.out);
      tables_out.Add(options.out.string() + ".json",
                     nlohmann::json{{"queries", truth.size()}, {"methods", json_methods}, {"position_curve", curves}}
                             .dump(2) +
                         "\n");
      tables_out.Commit();
    } catch (...) {
      // The curves belong to the tables: none of them without the rest.
      for (const auto& [group, unused] : methods.front().errors) {
        std::error_code ec;
        fs::remove(CurveFile(options.out, group), ec);
      }
      throw;
    }
    io.err << "eval: wrote " << options.out.string() << ".{md,csv,json} and " << curves["figures"].size()
           << " curve figures (" << options.out.filename().string() << "-curve-*.png)\n";
  }
  if (!options.html.empty()) {
    std::vector<HtmlFigure> figures;
    if (!options.figures.empty()) {
      const fs::path page_dir = fs::absolute(options.html).parent_path();
      for (HtmlFigure f : ReadFigureList(options.figures)) {
        f.file = fs::relative(fs::absolute(options.figures / f.file), page_dir).generic_string();
        figures.push_back(f);
      }
    }
    WriteHtmlReport(options.html, "proca: localization accuracy", "Scored against " + options.dataset.string() + ".",
                    options.out.string() + ".json", {}, figures);
    io.err << "eval: wrote " << options.html.string() << '\n';
  }
  return 0;
}

}  // namespace

void AddEvalCommand(CLI::App& app, CommandAction* run) {
  auto options = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand("eval", "Score poses against ground truth: the benchmark's accuracy tables");
  Reads(cmd->add_option("--poses", options->poses, "Submission file(s), 'name qw qx qy qz tx ty tz'; one table row each"))
      ->required();
  cmd->add_option("--label", options->labels, "Row label per --poses (default: the file name)");
  Reads(cmd->add_option("--dataset", options->dataset, "CMU-Seasons layout with camera-poses/ ground truth"))->required();
  cmd->add_option("--slices", options->slices, "Only these slices (default: every slice with ground truth)")
      ->delimiter(',');
  cmd->add_option("--query-stride", options->query_stride,
                  "Score only every Nth query name (sorted) of each slice, as localize --query-stride did")
      ->capture_default_str()
      ->check(Above(0));
  WritesBeside(cmd->add_option("--out", options->out, "Write OUT.md, OUT.csv and OUT.json"), {".md", ".csv", ".json"});
  Writes(cmd->add_option("--html", options->html, "Also write an HTML page of the tables (needs --out)"));
  Reads(cmd->add_option("--figures", options->figures, "With --html: a proca figures folder to show on the page"));
  cmd->callback([run, options] { *run = [options](const CommandIo& io) { return Run(*options, io); }; });
}

}  // namespace proca
