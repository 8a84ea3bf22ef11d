// proca synth: render the embedded synthetic benchmark.
#include <memory>

#include <spdlog/spdlog.h>

#include "dataset/synth/synth.h"
#include "pipeline/cli.h"
#include "pipeline/commands.h"
#include "pipeline/option_checks.h"
#include "pipeline/progress_bar.h"
#include "pipeline/path_options.h"

namespace proca {

void AddSynthCommand(CLI::App& app, CommandAction* run) {
  auto options = std::make_shared<SynthOptions>();
  CLI::App* cmd = app.add_subcommand(
      "synth", "Render the embedded synthetic benchmark in the Extended CMU-Seasons layout");
  cmd->add_option("--preset", options->preset, "tiny (tests), small (demo) or full")
      ->check(CLI::IsMember(SynthPresetNames()))
      ->capture_default_str();
  cmd->add_option("--seed", options->seed, "World, traffic and light are fixed by the seed")->capture_default_str();
  Writes(cmd->add_option("--out", options->out, "Output folder"))->required();
  cmd->add_flag("--force", options->force, "Replace the contents of a non-empty output folder");
  cmd->add_option("--width", options->width, "Image width (default: the preset's)")->check(AtLeast(1));
  cmd->add_option("--height", options->height, "Image height (default: the preset's)")->check(AtLeast(1));
  cmd->add_option("--reference-frames", options->reference_frames, "Reference frames per camera and slice")->check(AtLeast(0));
  cmd->add_option("--slices", options->slices,
                  "Render only these slices (comma-separated; the world is still the whole preset's)")->check(AtLeast(0))
      ->delimiter(',');
  cmd->add_option("--query-spacing", options->query_spacing_m, "Metres between query frames")->check(Above(0));
  cmd->add_option("--train-frames", options->train_frames, "Training frames per domain and camera")->check(AtLeast(0));
  cmd->add_option("--gps-noise", options->gps_noise_m, "Sigma (m) of the noise added to gps.txt")->check(AtLeast(0))
      ->capture_default_str();
  cmd->add_option("--occluded-share", options->occluded_share,
                  "An image is occluded when dynamic objects cover more than this share")
      ->capture_default_str();
  cmd->add_option("--threads", options->threads, "Rendering threads")->capture_default_str()->check(AtLeast(1));
  cmd->callback([run, options] {
    *run = [options](const CommandIo& io) {
      spdlog::info("synth: preset {}, seed {}, into {}", options->preset, options->seed, options->out.string());
      ProgressBar bar(io.err, "synth", "img", io.interactive);
      const SynthSummary s = RenderSyntheticBenchmark(
          *options, [&bar](std::size_t done, std::size_t total) { bar.Update(done, total); });
      bar.Finish();
      io.out << "synth: " << s.reference_images << " reference, " << s.query_images << " query ("
             << s.occluded_queries << " occluded), " << s.training_images << " training images; slices";
      for (int n : s.slices) io.out << ' ' << n;
      io.out << "; " << static_cast<int>(s.seconds + 0.5) << " s" << (s.resumed ? " (resumed)" : "") << '\n'
             << "synth: wrote " << options->out.string() << " (contact sheet: contact-sheet.png)\n";
      return static_cast<int>(kExitOk);
    };
  });
}

}  // namespace proca
