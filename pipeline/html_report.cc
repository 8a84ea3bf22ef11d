#include "pipeline/html_report.h"

#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/input_error.h"
#include "core/text_io.h"
#include "eval/benchmark_tables.h"
#include "pipeline/version.h"

namespace proca {

namespace fs = std::filesystem;
using nlohmann::json;

std::string HtmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string HtmlTable(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  std::ostringstream h;
  h << "<table>\n<tr>";
  for (const std::string& c : header) h << "<th>" << HtmlEscape(c) << "</th>";
  h << "</tr>\n";
  for (const auto& r : rows) {
    h << "<tr>";
    for (std::size_t i = 0; i < r.size(); ++i) h << (i == 0 ? "<th>" : "<td>") << HtmlEscape(r[i]) << (i == 0 ? "</th>" : "</td>");
    h << "</tr>\n";
  }
  h << "</table>\n";
  return h.str();
}

std::string EvalTablesHtml(const fs::path& eval_json) {
  std::ifstream in(eval_json);
  if (!in) throw InputError::InFile(eval_json.string(), "cannot read the eval report");
  const json j = json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("methods") || !j["methods"].is_array()) {
    throw InputError::InFile(eval_json.string(), "is not a proca eval JSON report (no \"methods\")");
  }
  std::ostringstream h;
  h << "<p>Share of queries (%) within (0.25 m, 2°) / (0.5 m, 5°) / (5 m, 10°); " << j.value("queries", 0)
    << " queries with ground truth, missing poses count as failures.</p>\n";
  for (const BenchmarkTableKind& kind : BenchmarkTableKinds()) {
    std::vector<std::string> header = {"method"};
    for (const std::string& c : *kind.columns) header.push_back(c);
    header.push_back("All");
    std::vector<std::vector<std::string>> rows;
    for (const json& m : j["methods"]) {
      std::vector<std::string> row = {m.value("method", "?")};
      const json& groups = m["tables"][kind.title];
      for (std::size_t c = 1; c < header.size(); ++c) {
        std::string cell = "—";
        for (const json& g : groups) {
          if (g.value("group", "") != header[c]) continue;
          const json& w = g["within"];
          char buf[64];
          std::snprintf(buf, sizeof buf, "%.1f / %.1f / %.1f", 100 * w[0].get<double>(), 100 * w[1].get<double>(),
                        100 * w[2].get<double>());
          cell = buf;
        }
        row.push_back(cell);
      }
      rows.push_back(row);
    }
    h << "<h3>" << HtmlEscape(kind.title) << "</h3>\n" << HtmlTable(header, rows);
  }
  return h.str();
}

namespace {

// The cumulative position curves an eval report lists (position_curve.figures,
// files beside the report), as figures with paths relative to the page.
std::string CurveFiguresHtml(const fs::path& eval_json, const fs::path& html) {
  std::ifstream in(eval_json);
  const json j = json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("position_curve")) return "";
  const json& figures = j["position_curve"].value("figures", json::array());
  if (!figures.is_array() || figures.empty()) return "";
  const fs::path page_dir = fs::absolute(html).parent_path();
  std::ostringstream h;
  h << "<h3>Cumulative position error</h3>\n";
  for (const json& f : figures) {
    const fs::path file = fs::absolute(eval_json).parent_path() / f.value("file", "");
    h << "<figure><img src=\"" << HtmlEscape(fs::relative(file, page_dir).generic_string()) << "\" alt=\""
      << HtmlEscape(f.value("caption", "")) << "\"><figcaption>" << HtmlEscape(f.value("caption", ""))
      << "</figcaption></figure>\n";
  }
  return h.str();
}

}  // namespace

void WriteHtmlReport(const fs::path& html, const std::string& title, const std::string& intro,
                     const fs::path& eval_json, const std::vector<HtmlSection>& sections,
                     const std::vector<HtmlFigure>& figures) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << HtmlEscape(title) << "</title>\n"
    << "<style>body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em}"
       "table{border-collapse:collapse;margin:.5em 0 1.5em}th,td{border:1px solid #ccc;padding:.25em .6em;"
       "text-align:right;font-variant-numeric:tabular-nums}tr>th:first-child{text-align:left}"
       "figure{margin:1em 0}img{max-width:100%}figcaption{color:#444}</style></head><body>\n"
    << "<h1>" << HtmlEscape(title) << "</h1>\n<p>" << HtmlEscape(intro) << "</p>\n";
  if (!eval_json.empty()) {
    h << "<h2>Localization accuracy</h2>\n" << EvalTablesHtml(eval_json) << CurveFiguresHtml(eval_json, html);
  }
  for (const HtmlSection& s : sections) h << "<h2>" << HtmlEscape(s.title) << "</h2>\n" << s.html;
  if (!figures.empty()) h << "<h2>Figures</h2>\n";
  for (const HtmlFigure& f : figures) {
    h << "<figure><img src=\"" << HtmlEscape(f.file) << "\" alt=\"" << HtmlEscape(f.caption) << "\"><figcaption>"
      << HtmlEscape(f.caption) << "</figcaption></figure>\n";
  }
  h << "<p><small>proca " << Version() << "</small></p>\n</body></html>\n";
  WriteFileAtomically(html, h.str());
}

}  // namespace proca
