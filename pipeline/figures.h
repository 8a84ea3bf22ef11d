// The figures of the report (`proca figures`, and the demo's last stage).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/html_report.h"

namespace proca {

struct FiguresOptions {
  std::filesystem::path dataset, model, model_all, log, out;
  int slice = -1;                   // -1: the dataset's first slice
  std::string condition = "Snow";   // of the query sequence (Table I column)
  std::string camera = "c0";
  int places = 24;
  int threads = 2;
  // The run's training data, for the translation check (proca translate);
  // empty: DATASET/training when it exists, else no check.
  std::filesystem::path training;
};

struct FiguresResult {
  std::vector<HtmlFigure> figures;  // files relative to options.out
  std::string diagonal_top1;        // JSON: per similarity panel, share of rows whose best column is its own
  std::string translation_check;    // one line of translation-check.png's scores (empty: no check)
};

// Writes similarity.png, pairs.png (with a log), translations.png (when the
// run has grids), translation-check.png (when the run translates and its
// training data is at hand) and figures.json into o.out.
FiguresResult WriteFigures(const FiguresOptions& options);
// The list figures.json in `dir` holds.
std::vector<HtmlFigure> ReadFigureList(const std::filesystem::path& dir);

}  // namespace proca
