#include "pipeline/cli.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/output_lock.h"
#include "dataset/synth/image_files.h"
#include "pipeline/version.h"
#include "support/proca_cli.h"
#include "support/temp_dir.h"

#include "cli_map_checks.h"

namespace proca {
namespace {

using ::testing::HasSubstr;

using testing::CliRun;
using testing::Proca;

constexpr const char* kCommands[] = {"synth", "map", "train", "index", "recall", "localize",
                                     "eval",  "baseline", "figures", "export", "merge", "demo"};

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

TEST(CliTest, CommandHelpWorks) {
  const CliRun r = Proca({"localize", "--help"});
  EXPECT_EQ(r.code, kExitOk);
  EXPECT_THAT(r.out, HasSubstr("coarse-to-fine"));
}

TEST(CliTest, UsageErrorsExitWithTwo) {
  EXPECT_EQ(Proca({}).code, kExitUsage);
  EXPECT_EQ(Proca({"frobnicate"}).code, kExitUsage);
  const CliRun r = Proca({"--log-level", "loud", "eval"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_THAT(r.err, HasSubstr("--log-level"));
}

// Numbers that mean nothing are refused when the line is parsed, in words.
TEST(CliTest, MeaninglessNumbersAreRefusedAtParseTime) {
  const std::vector<std::string> localize = {"localize", "--map", "m", "--dataset", "d", "--slice", "1", "--out", "o"};
  const auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = localize;
    args.insert(args.end(), extra.begin(), extra.end());
    return Proca(args);
  };
  CliRun r = with({"--top-k", "0"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_THAT(r.err, HasSubstr("--top-k: must be at least 1, got 0"));
  r = with({"--ransac-px", "nan"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_THAT(r.err, HasSubstr("must be a number, got 'nan'"));
  for (const std::vector<std::string>& bad : std::vector<std::vector<std::string>>{
           {"--ransac-px", "-1"}, {"--ransac-px", "0"}, {"--ratio", "0"}, {"--ratio", "1.5"},
           {"--max-features", "0"}, {"--threads", "0"}, {"--threads", "-2"}, {"--oracle-max-angle", "-1"},
           {"--min-inliers", "0"}}) {
    r = with(bad);
    EXPECT_EQ(r.code, kExitUsage) << bad[0] << " " << bad[1];
    EXPECT_THAT(r.err, HasSubstr(bad[0] + ": must be")) << bad[0] << " " << bad[1];
  }
  r = Proca({"train", "--data", "d", "--out", "o", "--grid-every", "-1"});
  EXPECT_THAT(r.err, HasSubstr("--grid-every: must be at least 0, got -1"));
  r = Proca({"train", "--data", "d", "--out", "o", "--threads", "0"});
  EXPECT_THAT(r.err, HasSubstr("--threads: must be at least 1, got 0"));
  r = Proca({"map", "--dataset", "d", "--slice", "1", "--out", "o", "--sequential-overlap", "-1"});
  EXPECT_THAT(r.err, HasSubstr("--sequential-overlap: must be at least 1, got -1"));
}

TEST(CliTest, SynthRendersTheTinyPreset) {
  testing::TempDir dir;
  const CliRun r = Proca({"synth", "--preset", "tiny", "--out", (dir / "b").string()});
  EXPECT_EQ(r.code, kExitOk) << r.err;
  EXPECT_THAT(r.out, HasSubstr("120 reference, 120 query"));
  EXPECT_THAT(r.err, HasSubstr("synth ["));  // the progress bar
  EXPECT_TRUE(std::filesystem::exists(dir / "b" / "slice3" / "ground-truth-database-images-slice3.txt"));
  // A second run refuses to overwrite, in one line, naming the folder.
  const CliRun again = Proca({"synth", "--preset", "tiny", "--out", (dir / "b").string()});
  EXPECT_EQ(again.code, kExitError);
  EXPECT_THAT(again.err, HasSubstr("proca: error: " + (dir / "b").string() + ": already holds this benchmark"));
  const CliRun forced = Proca({"synth", "--preset", "tiny", "--out", (dir / "b").string(), "--force"});
  EXPECT_EQ(forced.code, kExitOk) << forced.err;
}

TEST(CliTest, SynthBadOptions) {
  const CliRun unknown = Proca({"synth", "--preset", "huge", "--out", "/tmp/x"});
  EXPECT_EQ(unknown.code, kExitUsage);
  EXPECT_THAT(unknown.err, HasSubstr("--preset"));
  EXPECT_EQ(Proca({"synth"}).code, kExitUsage);  // --out is required
  const CliRun unwritable = Proca({"synth", "--preset", "tiny", "--out", "/proc/proca-no"});
  EXPECT_EQ(unwritable.code, kExitError);
  EXPECT_THAT(unwritable.err, HasSubstr("proca: error: /proc/proca-no: cannot create folder"));
}

TEST(CliTest, MapBuildsResumesAndReports) {
  testing::TempDir dir;
  const std::string data = (dir / "d").string(), map = (dir / "m").string();
  ASSERT_EQ(Proca({"synth", "--preset", "tiny", "--reference-frames", "8", "--train-frames", "2", "--out", data}).code,
            kExitOk);
  const CliRun built = Proca({"map", "--dataset", data, "--slice", "3", "--out", map});
  ASSERT_EQ(built.code, kExitOk) << built.err;
  EXPECT_THAT(built.out, HasSubstr("images 16, points"));
  EXPECT_THAT(built.err, HasSubstr("map [6/6] store"));
  EXPECT_TRUE(std::filesystem::exists(dir / "m" / "report.json"));
  // A second run finds every step done.
  const CliRun again = Proca({"map", "--dataset", data, "--slice", "3", "--out", map});
  EXPECT_EQ(again.code, kExitOk);
  EXPECT_THAT(again.err, HasSubstr("triangulation (done earlier)"));
  const CliRun stats = Proca({"map", "--stats", map, "--mesh", data + "/scene.ply", "--export-ply",
                              (dir / "cloud.ply").string(), "--voxel", "0.2"});
  EXPECT_EQ(stats.code, kExitOk) << stats.err;
  EXPECT_THAT(stats.out, HasSubstr("point-to-mesh distance: median"));
  EXPECT_THAT(stats.out, HasSubstr("points to " + (dir / "cloud.ply").string()));

  ASSERT_NO_FATAL_FAILURE(CheckIndexAndRecallOnMap(dir, data, map));
  ASSERT_NO_FATAL_FAILURE(CheckRerankMapsOnMap(dir, data, map));
  std::string poses;
  ASSERT_NO_FATAL_FAILURE(CheckLocalizeOnMap(dir, data, map, &poses));
  ASSERT_NO_FATAL_FAILURE(CheckPriorsOnMap(dir, data, map));
  ASSERT_NO_FATAL_FAILURE(CheckSequenceOnMap(dir, data, map));
  ASSERT_NO_FATAL_FAILURE(CheckRigOnMap(dir, data, map));
  ASSERT_NO_FATAL_FAILURE(CheckInputsAtEntryOnMap(dir, data, map));
  CheckPeerAndEvalOnMap(dir, data, map, poses);
  ASSERT_NO_FATAL_FAILURE(CheckProvidedModel(dir, data, map));
  // An ENU origin given later re-stores the map with it (only that step
  // runs again); localized poses then have a place on the globe.
  const CliRun placed = Proca({"map", "--dataset", data, "--slice", "3", "--out", map, "--origin", "40.44", "-79.99",
                               "230"});
  ASSERT_EQ(placed.code, kExitOk) << placed.err;
  EXPECT_THAT(placed.err, HasSubstr("triangulation (done earlier)"));
  EXPECT_THAT(placed.err, ::testing::Not(HasSubstr("store (done earlier)")));
  const std::string geo = (dir / "geo.txt").string();
  ASSERT_EQ(Proca({"localize", "--map", map, "--dataset", data, "--slice", "3", "--retrieval", "oracle", "--out", geo,
                   "--limit", "3"})
                .code,
            kExitOk);
  std::ifstream geo_table(geo + ".poses.csv");
  std::string header;
  std::getline(geo_table, header);
  EXPECT_THAT(header, HasSubstr(",latitude_deg,longitude_deg,height_m,heading_deg,pitch_deg,roll_deg"));
  int placed_rows = 0;
  for (std::string row; std::getline(geo_table, row);) {
    std::vector<std::string> fields;
    std::stringstream split(row);
    for (std::string f; std::getline(split, f, ',');) fields.push_back(f);
    if (fields.size() < 20 || fields[2].empty()) continue;  // no pose (the broken query)
    ++placed_rows;
    EXPECT_NEAR(std::stod(fields[14]), 40.44, 0.05) << row;  // the tiny world spans a few hundred metres
    EXPECT_NEAR(std::stod(fields[15]), -79.99, 0.05) << row;
    EXPECT_GE(std::stod(fields[17]), 0) << row;  // heading
    EXPECT_LT(std::stod(fields[17]), 360) << row;
  }
  EXPECT_GE(placed_rows, 1);
  // On the geo-tagged map a --prior-wgs84 height beyond 10,000 km is refused on its line (PCL aborted on it).
  const std::filesystem::path high = dir.Write("high.txt", "img_00000_c0_1283358079747625us.jpg 40.44 -79.99 -1e300\n");
  const CliRun far = Proca({"localize", "--map", map, "--dataset", data, "--slice", "3", "--retrieval", "oracle",
                            "--prior", high.string(), "--prior-wgs84", "--out", (dir / "high-poses.txt").string()});
  EXPECT_EQ(far.code, kExitError);
  EXPECT_THAT(far.err, HasSubstr(high.string() + ":1: height must be within 10,000 km"));
  const CliRun bad_origin = Proca({"map", "--dataset", data, "--slice", "3", "--out", map, "--origin", "95", "0", "0"});
  EXPECT_EQ(bad_origin.code, kExitError);
  EXPECT_THAT(bad_origin.err, HasSubstr("ENU origin must be a valid latitude"));
}

TEST(CliTest, MapBadInputIsOneLine) {
  testing::TempDir dir;
  const CliRun none = Proca({"map", "--out", (dir / "m").string()});
  EXPECT_EQ(none.code, kExitError);
  EXPECT_THAT(none.err, HasSubstr("proca: error: give --dataset DIR --slice N, --images DIR --model POSES, or --images DIR --gps FILE"));
  const auto junk = dir.Write("junk.proca", "not a map");
  const CliRun stats = Proca({"map", "--stats", junk.string()});
  EXPECT_EQ(stats.code, kExitError);
  EXPECT_EQ(stats.err, "proca: error: " + junk.string() + ": not a proca map store\n");
  const CliRun missing = Proca({"map", "--dataset", (dir / "nope").string(), "--slice", "3", "--out", (dir / "m").string()});
  EXPECT_EQ(missing.code, kExitError);
  EXPECT_THAT(missing.err, HasSubstr("dataset folder does not exist"));
  const CliRun gps = Proca({"map", "--gps", "g.txt", "--out", (dir / "m").string()});
  EXPECT_EQ(gps.code, kExitError);
  EXPECT_THAT(gps.err, HasSubstr("--gps needs --images DIR and --intrinsics FILE"));
  // --model FILE.nvm reads VisualSfM's model; a bad line is named.
  dir.Write("imgs/a.jpg", "x");
  const auto nvm = dir.Write("slice2.nvm", "NVM_V3\n1\na.jpg 868.99 1 0 0 0 1 2\n");
  const CliRun bad_nvm = Proca({"map", "--images", (dir / "imgs").string(), "--model", nvm.string(), "--out",
                                (dir / "m").string()});
  EXPECT_EQ(bad_nvm.code, kExitError);
  EXPECT_EQ(bad_nvm.err, "proca: error: " + nvm.string() +
                             ":3: expected 11 fields (name focal qw qx qy qz cx cy cz radial 0), got 8\n");
}

TEST(CliTest, TrainRunsAndResumesAndRefusesBadInput) {
  testing::TempDir dir;
  // Two appearance domains as plain folders, eight tiny frames each.
  for (const char* domain : {"summer", "winter"}) {
    for (int i = 0; i < 8; ++i) {
      const std::string name = std::string("data/") + domain + "/f" + std::to_string(i) + ".ppm";
      std::string ppm = "P6 40 30 255\n";
      for (int p = 0; p < 40 * 30; ++p) {
        ppm += static_cast<char>((p * (i + 3)) % 256);
        ppm += static_cast<char>(domain[0] == 's' ? 200 : 40);
        ppm += static_cast<char>((p / 40) * 8);
      }
      dir.Write(name, ppm);
    }
  }
  const std::string data = (dir / "data").string(), run = (dir / "run").string();
  CliRun r = Proca({"train", "--data", data, "--out", run, "--iters", "2", "--report", (dir / "r.json").string()});
  EXPECT_EQ(r.code, kExitOk) << r.err;
  EXPECT_THAT(r.out, HasSubstr("iter-00000002.pt"));
  EXPECT_TRUE(std::filesystem::exists(dir / "r.json"));
  r = Proca({"train", "--data", data, "--out", run, "--iters", "3", "--resume"});
  EXPECT_EQ(r.code, kExitOk) << r.err;
  EXPECT_THAT(r.err, HasSubstr("iterations 3..3"));
  r = Proca({"train", "--data", data, "--out", run, "--iters", "4"});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr("pass --resume"));
  // --resume into a mistyped folder does not start a new run.
  r = Proca({"train", "--data", data, "--out", (dir / "rnu").string(), "--iters", "4", "--resume"});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr("--resume, but there is no training run here"));
  EXPECT_FALSE(std::filesystem::exists(dir / "rnu"));
  r = Proca({"train", "--data", (dir / "none").string(), "--out", (dir / "r2").string()});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr("proca: error: " + (dir / "none").string() + ": training data folder not found\n"));
  r = Proca({"train", "--data", data, "--out", (dir / "r3").string(), "--weight", "sharpness=2"});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr("unknown loss 'sharpness'"));
  r = Proca({"train", "--data", data, "--out", (dir / "r4").string(), "--iters", "1", "--batch-pairs", "2",
             "--weight-decay", "0"});
  EXPECT_EQ(r.code, kExitOk) << r.err;

  // The translation check of the run, on held-out frames.
  r = Proca({"translate", "--model", run, "--data", data, "--frames", "5:", "--pairs", "4", "--sheet",
             (dir / "sheet.png").string(), "--report", (dir / "t.json").string()});
  EXPECT_EQ(r.code, kExitOk) << r.err;
  EXPECT_THAT(r.out, HasSubstr("translate: 4 pairs, 2 appearance domains (chance 50.0 %)"));
  EXPECT_TRUE(std::filesystem::exists(dir / "sheet.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "t.json"));
  r = Proca({"translate", "--model", run, "--data", data, "--frames", "9:"});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr("at least two appearance domains, found 0"));
}

TEST(CliTest, LogLevelIsAccepted) {
  const CliRun r = Proca({"--log-level", "debug", "eval", "--help"});
  EXPECT_EQ(r.code, kExitOk);
  EXPECT_THAT(r.out, HasSubstr("--query-stride"));
}

}  // namespace
}  // namespace proca
