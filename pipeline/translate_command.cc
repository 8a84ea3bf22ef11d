// proca translate: score and show what a trained run's generator does — the
// scene of one image in the weather of another (see translation_check.h).
#include <memory>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "core/text_io.h"
#include "learning/translation_check.h"
#include "pipeline/commands.h"
#include "pipeline/frame_range.h"
#include "pipeline/option_checks.h"
#include "pipeline/progress_bar.h"
#include "pipeline/path_options.h"

namespace proca {
namespace {

struct TranslateCliOptions {
  TranslationCheckOptions check;
  std::string frames;
  std::filesystem::path report;
};

nlohmann::json ScoresJson(const TranslationScores& s) { return {{"weather", s.weather}, {"scene", s.scene}}; }

int Run(TranslateCliOptions& options, const CommandIo& io) {
  if (!options.frames.empty()) {
    const FrameRange r = FrameRange::Parse(options.frames, "--frames");
    options.check.subset.first = r.first;
    options.check.subset.last = r.last;
  }
  spdlog::info("translate: {} pairs of {} through {}", options.check.pairs, options.check.data.string(), options.check.model.string());
  ProgressBar bar(io.err, "read images", "images", io.interactive);
  const TranslationCheck c = CheckTranslations(options.check, [&](std::size_t d, std::size_t n) {
    bar.Update(d, n);
    if (d == n) bar.Finish();
  });
  char line[512];
  std::snprintf(line, sizeof line,
                "translate: %d pairs, %d appearance domains (chance %.1f %%)\n"
                "  weather (colour classifier names the target domain): translations %.1f %%, inputs untranslated "
                "%.1f %%, real images %.1f %%, self-reconstructions %.1f %%\n"
                "  scene (best structural match is the source image): translations %.1f %%, self-reconstructions "
                "%.1f %%\n",
                c.pairs, c.domains, 100.0 / c.domains, 100 * c.translated.weather, 100 * c.weather_of_inputs,
                100 * c.weather_of_real, 100 * c.reconstructed.weather, 100 * c.translated.scene,
                100 * c.reconstructed.scene);
  io.out << line;
  if (!options.check.sheet.empty()) io.out << "wrote " << options.check.sheet.string() << '\n';
  if (!options.report.empty()) {
    const nlohmann::json r = {{"checkpoint", c.checkpoint.string()},
                              {"data", options.check.data.string()},
                              {"frames", options.frames},
                              {"pairs", c.pairs},
                              {"seed", options.check.seed},
                              {"domains", c.domains},
                              {"weather_of_real", c.weather_of_real},
                              {"weather_of_inputs", c.weather_of_inputs},
                              {"translated", ScoresJson(c.translated)},
                              {"reconstructed", ScoresJson(c.reconstructed)}};
    try {
      WriteFileAtomically(options.report, r.dump(1) + "\n");
    } catch (...) {  // the sheet and the report are one output
      std::error_code ec;
      if (!options.check.sheet.empty()) std::filesystem::remove(options.check.sheet, ec);
      throw;
    }
  }
  return 0;
}

}  // namespace

void AddTranslateCommand(CLI::App& app, CommandAction* run) {
  auto options = std::make_shared<TranslateCliOptions>();
  TranslationCheckOptions& c = options->check;
  CLI::App* cmd = app.add_subcommand(
      "translate", "Score a PROCA run's translations (weather changed, scene kept) and write a sheet of them");
  Reads(cmd->add_option("--model", c.model, "Run folder (newest checkpoint) or checkpoint file"))->required();
  Reads(cmd->add_option("--data", c.data, "Images in the training layout the run was trained on (same domains)"))
      ->required();
  cmd->add_option("--frames", options->frames, "FIRST:LAST: check on these sorted positions of each domain folder "
                                         "(the frames held out of training)");
  cmd->add_option("--pairs", c.pairs, "Pairs (x, y) of different appearance")->capture_default_str()->check(
      Above(0));
  cmd->add_option("--seed", c.seed, "Seed of the pair draw")->capture_default_str();
  Writes(cmd->add_option("--sheet", c.sheet, "PNG: rows of x | y | x in y's appearance | x reconstructed"));
  cmd->add_option("--sheet-rows", c.sheet_rows, "Pairs on the sheet")->capture_default_str()->check(
      Above(0));
  cmd->add_option("--threads", c.threads, "CPU threads")->capture_default_str()->check(AtLeast(1));
  Writes(cmd->add_option("--report", options->report, "Write the scores as JSON here"));
  cmd->callback([run, options] { *run = [options](const CommandIo& io) { return Run(*options, io); }; });
}

}  // namespace proca
