// The built subcommands of `proca`. Each Add...Command registers its
// options on `app` and, when the subcommand is chosen, sets *run to the
// action that RunCli calls after parsing.
#pragma once

#include <functional>
#include <ostream>

#include <CLI/CLI.hpp>

namespace proca {

struct CommandIo {
  std::ostream& out;
  std::ostream& err;
  bool interactive;  // stderr is a terminal: redraw progress bars in place
};

using CommandAction = std::function<int(const CommandIo&)>;
using AddCommandFn = void (*)(CLI::App& app, CommandAction* run);

void AddSynthCommand(CLI::App& app, CommandAction* run);
void AddMapCommand(CLI::App& app, CommandAction* run);
void AddLocalizeCommand(CLI::App& app, CommandAction* run);
void AddIndexCommand(CLI::App& app, CommandAction* run);
void AddRecallCommand(CLI::App& app, CommandAction* run);
void AddEvalCommand(CLI::App& app, CommandAction* run);
void AddBaselineCommand(CLI::App& app, CommandAction* run);
void AddTrainCommand(CLI::App& app, CommandAction* run);
void AddFiguresCommand(CLI::App& app, CommandAction* run);
void AddTranslateCommand(CLI::App& app, CommandAction* run);
void AddDemoCommand(CLI::App& app, CommandAction* run);
void AddExportCommand(CLI::App& app, CommandAction* run);
void AddMergeCommand(CLI::App& app, CommandAction* run);
void AddViewCommand(CLI::App& app, CommandAction* run);
void AddPairsCommand(CLI::App& app, CommandAction* run);

// Every command above on `app`, as RunCli adds them.
void AddCommands(CLI::App& app, CommandAction* run);

}  // namespace proca
