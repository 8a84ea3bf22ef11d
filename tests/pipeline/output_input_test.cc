// Rule 1 of docs/formats.md, enumerated: every command with each of its
// outputs (and each name derived from one: OUT.jsonl, OUT.lock…) aimed at
// each of its inputs in turn is refused, naming both, before any work; and
// every text option of every command is either declared as a path it reads
// or writes, or listed here as not a path, so a new option cannot slip by.
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pipeline/cli.h"
#include "pipeline/commands.h"
#include "pipeline/path_options.h"
#include "support/proca_cli.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::CliRun;
using testing::Proca;

// Text options that do not name a file or folder.
const std::set<std::string> kNotPaths = {
    "--retrieval", "--mode",    "--descriptor", "--proca-projection", "--index-type", "--format",
    "--label",     "--condition", "--camera",   "--profile",          "--variant",    "--preset",
    "--shard",     "--weight",  "--frames",     "--colmap-slice",     "--place-grading", "--device",
    "--query-prefix", "--reference-prefix"};

struct Command {
  std::vector<std::string> words;  // "baseline", "colmap"
  const CLI::App* app;
};

void Leaves(const CLI::App* app, std::vector<std::string> words, std::vector<Command>* out) {
  const auto subs = app->get_subcommands([](const CLI::App*) { return true; });
  if (!words.empty() && subs.empty()) out->push_back({words, app});
  for (const CLI::App* sub : subs) {
    std::vector<std::string> w = words;
    w.push_back(sub->get_name());
    Leaves(sub, w, out);
  }
}

class OutputInputTest : public ::testing::Test {
 protected:
  OutputInputTest() {
    AddCommands(app_, &action_);
    Leaves(&app_, {}, &commands_);
  }
  std::vector<const PathOptionScope::Entry*> EntriesOf(const CLI::App* app, bool output) const {
    std::vector<const PathOptionScope::Entry*> found;
    for (const CLI::Option* opt : app->get_options()) {
      for (const auto& e : scope_.Entries()) {
        if (e.option == opt && e.output == output) found.push_back(&e);
      }
    }
    return found;
  }

  const PathOptionScope scope_;  // before the app: the commands declare into it
  CLI::App app_{"proca"};
  CommandAction action_;
  std::vector<Command> commands_;
};

// `--name value`, or the bare value of a positional.
void Give(const CLI::Option* opt, const std::string& value, std::vector<std::string>* args) {
  if (opt->get_name().rfind("-", 0) == 0) args->push_back(opt->get_name());
  args->push_back(value);
}

// An input that looks like anything a command reads: a folder with a map
// store, the record of its reference images and one image.
fs::path FakeInput(const testing::TempDir& dir, const std::string& name) {
  const fs::path root = dir / "inputs" / name;
  dir.Write("inputs/" + name + "/map.proca", "store");
  dir.Write("inputs/" + name + "/images/a.jpg", "jpeg");
  dir.Write("inputs/" + name + "/logs/input.txt", (root / "images").string() + "\n");
  return root;
}

std::string Content(const fs::path& p) {
  if (!fs::is_regular_file(p)) return "";
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST_F(OutputInputTest, EveryTextOptionIsDeclaredOrNotAPath) {
  for (const Command& c : commands_) {
    for (const CLI::Option* opt : c.app->get_options()) {
      if (opt->get_type_name() != "TEXT" || kNotPaths.count(opt->get_name())) continue;
      EXPECT_TRUE(scope_.Declared(opt)) << c.words.front() << " " << opt->get_name()
                                         << " is text: declare it with Reads/Writes or list it as not a path";
    }
  }
}

TEST_F(OutputInputTest, EveryOutputAimedAtEveryInputIsRefused) {
  std::size_t refused = 0;
  for (const Command& c : commands_) {
    const auto inputs = EntriesOf(c.app, false);
    const auto outputs = EntriesOf(c.app, true);
    if (outputs.empty() || inputs.empty()) continue;  // synth, demo: nothing read to protect
    const testing::TempDir dir;
    std::vector<std::string> base = c.words;
    std::vector<fs::path> targets;  // everything the inputs stand for
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      const fs::path value = FakeInput(dir, "in" + std::to_string(i));
      Give(inputs[i]->option, value.string(), &base);
      for (const NamedPath& p : inputs[i]->expand(value, inputs[i]->option->get_name())) {
        if (!fs::exists(p.path)) std::ofstream(p.path) << "input";  // PART.jsonl beside a part
        targets.push_back(p.path);
        if (fs::is_directory(p.path)) {
          targets.push_back(p.path / "images" / "a.jpg");  // a file in it (if the folder has one)
          targets.push_back(p.path / "a.jpg");
          targets.push_back(p.path / "new.out");  // a new file inside it
        }
      }
    }
    targets.push_back(dir / "inputs");  // a folder holding them
    const auto run = [&](const PathOptionScope::Entry* aimed, const std::string& value) {
      std::vector<std::string> args = base;
      for (std::size_t k = 0; k < outputs.size(); ++k) {
        Give(outputs[k]->option, outputs[k] == aimed ? value : (dir / ("fresh" + std::to_string(k))).string(), &args);
      }
      return Proca(args);
    };
    // The control: with every output elsewhere, rule 1 says nothing.
    EXPECT_THAT(run(nullptr, "").err, Not(HasSubstr("an input of this command"))) << c.words.front();
    for (const PathOptionScope::Entry* out : outputs) {
      // (An output written only beside its name, eval's OUT.md, is aimed by its suffixes below.)
      for (const fs::path& t : out->writes_value ? targets : std::vector<fs::path>()) {
        const bool existed = fs::exists(t);
        const std::string before = Content(t);
        const CliRun r = run(out, t.string());
        const std::string what = c.words.front() + " " + out->option->get_name() + " " + t.string();
        EXPECT_EQ(r.code, kExitError) << what;
        EXPECT_THAT(r.err, HasSubstr("an input of this command")) << what << ": " << r.err;
        EXPECT_THAT(r.err, HasSubstr(t.string())) << what;
        EXPECT_EQ(fs::exists(t), existed) << what;
        EXPECT_EQ(Content(t), before) << what;
        ++refused;
      }
      // Each name derived from the output aimed at an input file: OUT is
      // chosen so that OUT + suffix is the input.
      for (const std::string& suffix : out->suffixes) {
        const fs::path input = dir.Write("derived/in" + suffix, "input");
        std::vector<std::string> args = c.words;
        for (std::size_t i = 0; i < inputs.size(); ++i) {
          Give(inputs[i]->option, i == 0 ? input.string() : FakeInput(dir, "in" + std::to_string(i)).string(), &args);
        }
        for (std::size_t k = 0; k < outputs.size(); ++k) {
          Give(outputs[k]->option,
               outputs[k] == out ? (dir / "derived" / "in").string() : (dir / ("fresh" + std::to_string(k))).string(),
               &args);
        }
        const CliRun r = Proca(args);
        const std::string what = c.words.front() + " " + out->option->get_name() + " +" + suffix;
        EXPECT_EQ(r.code, kExitError) << what;
        EXPECT_THAT(r.err, HasSubstr("would overwrite")) << what << ": " << r.err;
        EXPECT_EQ(Content(input), "input") << what;
        ++refused;
      }
    }
  }
  EXPECT_GT(refused, 200u);  // the enumeration really ran over the commands
  RecordProperty("refused", static_cast<int>(refused));
}

}  // namespace
}  // namespace proca
