// index.html: the benchmark tables of a `proca eval` JSON, extra sections
// (e.g. timings) and figures, in one self-contained page next to its PNGs.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace proca {

struct HtmlSection {
  std::string title;
  std::string html;  // already escaped / built with HtmlTable
};

struct HtmlFigure {
  std::string file;  // relative to the page
  std::string caption;
};

std::string HtmlEscape(const std::string& text);
// A table with a header row; cells are escaped.
std::string HtmlTable(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows);

// The three tables of eval_json (written by `proca eval --out`) as HTML.
// Throws InputError naming the file if it is not such a report.
std::string EvalTablesHtml(const std::filesystem::path& eval_json);

// Writes `html` atomically: title, intro (plain text), the tables of
// eval_json (skipped if empty), then sections, then figures.
void WriteHtmlReport(const std::filesystem::path& html, const std::string& title, const std::string& intro,
                     const std::filesystem::path& eval_json, const std::vector<HtmlSection>& sections,
                     const std::vector<HtmlFigure>& figures);

}  // namespace proca
