#include "pipeline/cli.h"

#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pipeline/version.h"

namespace proca {
namespace {

using ::testing::HasSubstr;

struct CliRun {
  int code;
  std::string out;
  std::string err;
};

CliRun Proca(std::vector<std::string> args) {
  args.insert(args.begin(), "proca");
  std::ostringstream out, err;
  const int code = RunCli(args, out, err);
  return {code, out.str(), err.str()};
}

constexpr const char* kCommands[] = {"map",  "train",  "index",   "localize",
                                     "eval",     "recall", "baseline", "demo"};

TEST(CliTest, HelpListsEveryCommand) {
  const CliRun r = Proca({"--help"});
  EXPECT_EQ(r.code, kExitOk);
  for (const char* c : kCommands) EXPECT_THAT(r.out, HasSubstr(c));
  EXPECT_THAT(r.out, HasSubstr("--log-level"));
}

TEST(CliTest, VersionIsPrinted) {
  const CliRun r = Proca({"--version"});
  EXPECT_EQ(r.code, kExitOk);
  EXPECT_THAT(r.out, HasSubstr(std::string("proca ") + Version()));
}

TEST(CliTest, CommandsNotBuiltYetSaySoAndFail) {
  for (const char* c : kCommands) {
    const CliRun r = Proca({c, "--some-option", "value"});
    EXPECT_EQ(r.code, kExitNotBuilt) << c;
    EXPECT_EQ(r.err, std::string("proca ") + c + ": not built yet\n");
  }
}

TEST(CliTest, CommandHelpWorks) {
  const CliRun r = Proca({"localize", "--help"});
  EXPECT_EQ(r.code, kExitOk);
  EXPECT_THAT(r.out, HasSubstr("coarse-to-fine"));
}

TEST(CliTest, UsageErrorsExitWithTwo) {
  EXPECT_EQ(Proca({}).code, kExitUsage);
  EXPECT_EQ(Proca({"frobnicate"}).code, kExitUsage);
  const CliRun r = Proca({"--log-level", "loud", "map"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_THAT(r.err, HasSubstr("--log-level"));
}

TEST(CliTest, LogLevelIsAccepted) {
  EXPECT_EQ(Proca({"--log-level", "debug", "eval"}).code, kExitNotBuilt);
}

}  // namespace
}  // namespace proca
