#include "pipeline/cli.h"

#include <exception>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <unistd.h>

#include "core/input_error.h"
#include "pipeline/commands.h"
#include "pipeline/option_checks.h"
#include "pipeline/path_options.h"
#include "pipeline/version.h"

namespace proca {
namespace {

const std::map<std::string, spdlog::level::level_enum> kLogLevels = {
    {"trace", spdlog::level::trace}, {"debug", spdlog::level::debug},
    {"info", spdlog::level::info},   {"warn", spdlog::level::warn},
    {"error", spdlog::level::err},   {"off", spdlog::level::off},
};

// Logs go to the error stream so that stdout carries only results.
void InstallLogger(std::ostream& err, spdlog::level::level_enum level) {
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(err, /*force_flush=*/true);
  sink->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  auto logger = std::make_shared<spdlog::logger>("proca", sink);
  logger->set_level(level);
  spdlog::set_default_logger(logger);
}

// Every unsigned option of `app` and its subcommands refuses a sign.
void CheckUnsignedOptions(CLI::App* app) {
  for (CLI::Option* opt : app->get_options()) {
    if (opt->get_type_name() == "UINT") opt->check(UnsignedInteger());
  }
  for (CLI::App* sub : app->get_subcommands([](CLI::App*) { return true; })) CheckUnsignedOptions(sub);
}

}  // namespace

void AddCommands(CLI::App& app, CommandAction* run) {
  for (const AddCommandFn add : {AddSynthCommand, AddMapCommand, AddLocalizeCommand, AddIndexCommand, AddRecallCommand,
                                 AddPairsCommand,
                                 AddEvalCommand, AddBaselineCommand, AddTrainCommand, AddFiguresCommand,
                                 AddTranslateCommand, AddExportCommand, AddMergeCommand, AddViewCommand, AddDemoCommand}) {
    add(app, run);
  }
  CheckUnsignedOptions(&app);
}

int RunCli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CLI::App app{"proca: visual localization under changing appearance and occlusion.\n"
               "Coarse-to-fine: PROCA place-code retrieval, then 2D-3D matching, RANSAC PnP\n"
               "and pose refinement against a COLMAP-triangulated reference map.",
               "proca"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("proca ") + Version());
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "Log verbosity")
      ->check(CLI::IsMember(kLogLevels))
      ->capture_default_str();

  CommandAction action;
  const PathOptionScope path_options;  // each command declares what it reads and writes
  AddCommands(app, &action);

  std::vector<std::string> reversed(args.rbegin(), args.rend() - (args.empty() ? 0 : 1));
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    // --help and --version arrive here as "errors" with exit code 0.
    const int code = app.exit(e, out, err);
    return code == 0 ? kExitOk : kExitUsage;
  }

  InstallLogger(err, kLogLevels.at(log_level));
  try {
    path_options.Check();  // rule 1: no output is an input, before any work
    if (action) return action({out, err, &err == &std::cerr && ::isatty(STDERR_FILENO) == 1});
    return kExitOk;
  } catch (const InputError& e) {
    err << "proca: error: " << e.what() << '\n';
    return kExitError;
  } catch (const std::filesystem::filesystem_error& e) {
    // An unwritable or vanished path is the user's to fix, not a bug: name it.
    err << "proca: error: " << e.path1().string() << ": " << e.code().message();
    if (!e.path2().empty()) err << " (with " << e.path2().string() << ")";
    err << '\n';
    return kExitError;
  } catch (const std::exception& e) {
    err << "proca: internal error: " << e.what() << '\n';
    return kExitError;
  }
}

}  // namespace proca
