#include "cli_map_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sqlite3.h>

#include "core/output_lock.h"
#include "dataset/synth/image_files.h"
#include "pipeline/cli.h"
#include "support/proca_cli.h"

namespace proca::testing {

using ::testing::HasSubstr;

// The index and recall commands on a built map: what they refuse to write
// over, bad descriptor parameters, output locks.
void CheckIndexAndRecallOnMap(const testing::TempDir& dir, const std::string& data, const std::string& map) {
  // proca index replaces only an index of this map: never unrelated files,
  // a regular file or the map itself.
  dir.Write("unrelated/notes.txt", "mine");
  const CliRun over = Proca({"index", "--map", map, "--retrieval", "tiny", "--out", (dir / "unrelated").string()});
  EXPECT_EQ(over.code, kExitError);
  EXPECT_THAT(over.err, HasSubstr("is not a proca index"));
  EXPECT_TRUE(std::filesystem::exists(dir / "unrelated" / "notes.txt"));
  const CliRun onto_map = Proca({"index", "--map", map, "--retrieval", "tiny", "--out", map});
  EXPECT_EQ(onto_map.code, kExitError);
  EXPECT_TRUE(std::filesystem::exists(dir / "m" / "map.proca"));
  dir.Write("file.txt", "x");
  EXPECT_THAT(Proca({"index", "--map", map, "--retrieval", "tiny", "--out", (dir / "file.txt").string()}).err,
              HasSubstr("exists and is not a folder"));
  // An --out that cannot be written is the user's error, named, and leaves nothing half-written.
  const CliRun unwritable = Proca({"index", "--map", map, "--retrieval", "tiny", "--out", (dir / "file.txt/idx").string()});
  EXPECT_EQ(unwritable.code, kExitError);
  EXPECT_THAT(unwritable.err, HasSubstr("proca: error: " + (dir / "file.txt/idx").string()));
  EXPECT_THAT(unwritable.err, HasSubstr("Not a directory"));
  EXPECT_THAT(unwritable.err, ::testing::Not(HasSubstr("internal error")));
  // And so is a map store given as a folder.
  std::filesystem::create_directories(dir / "fake" / "map.proca");
  EXPECT_THAT(Proca({"localize", "--map", (dir / "fake").string(), "--dataset", data, "--slice", "3", "--out",
                     (dir / "fake.txt").string()}).err,
              HasSubstr("is a folder, not a map store file"));
  const std::string idx = (dir / "idx").string();
  ASSERT_EQ(Proca({"index", "--map", map, "--retrieval", "tiny", "--out", idx}).code, kExitOk);
  const CliRun reindexed = Proca({"index", "--map", map, "--retrieval", "tiny", "--out", idx + "/"});
  EXPECT_EQ(reindexed.code, kExitOk) << reindexed.err;
  // Descriptor parameters that mean nothing are refused, on the command line
  // and in a saved descriptor.json (a zero patch used to loop forever):
  // a sign when the options are parsed, a bound when the descriptor is made.
  for (const char* bad : {"--tiny-patch=0", "--tiny-patch=-3", "--tiny-width=0"}) {
    const CliRun r = Proca({"index", "--map", map, "--retrieval", "tiny", bad, "--out", (dir / "bad").string()});
    EXPECT_EQ(r.code, kExitUsage) << bad;
    EXPECT_THAT(r.err, HasSubstr("must be at least 1, got")) << bad;
  }
  const CliRun huge = Proca({"index", "--map", map, "--retrieval", "tiny", "--tiny-height=100000", "--out",
                             (dir / "bad").string()});
  EXPECT_EQ(huge.code, kExitError);
  EXPECT_THAT(huge.err, HasSubstr("is out of range"));
  {
    std::ifstream in(dir / "idx" / "descriptor" / "descriptor.json");
    std::stringstream text;
    text << in.rdbuf();
    std::string json = text.str();
    const std::size_t at = json.find("\"tiny_patch\": 8");
    ASSERT_NE(at, std::string::npos) << json;
    json.replace(at, 15, "\"tiny_patch\": 0");
    dir.Write("idx/descriptor/descriptor.json", json);
  }
  const CliRun saved_bad = Proca({"recall", "--index", idx, "--map", map, "--dataset", data, "--slice", "3"});
  EXPECT_EQ(saved_bad.code, kExitError);
  EXPECT_THAT(saved_bad.err, HasSubstr("descriptor.json: --tiny-patch 0 is out of range"));
  // Recall without an index: the slice's references encoded in memory.
  const CliRun posed = Proca({"recall", "--dataset", data, "--slice", "3", "--retrieval", "tiny", "--report",
                              (dir / "recall.json").string(), "--curve", (dir / "recall.png").string()});
  EXPECT_EQ(posed.code, kExitOk) << posed.err;
  EXPECT_THAT(posed.out, HasSubstr("All | "));
  // The Recall@K curve, K = 1..50, agrees with the table's R@K.
  EXPECT_TRUE(std::filesystem::exists(dir / "recall.png"));
  {
    std::ifstream in(dir / "recall.json");
    const nlohmann::json report = nlohmann::json::parse(in);
    const std::vector<double> all = report.at("recall_curve").at("groups").at("All").get<std::vector<double>>();
    ASSERT_EQ(all.size(), 50u);
    EXPECT_TRUE(std::is_sorted(all.begin(), all.end()));
    const nlohmann::json& row = report.at("rows").back();
    ASSERT_EQ(row.at("group"), "All");
    EXPECT_DOUBLE_EQ(all[0], row.at("recall").at("R@1").get<double>());
    EXPECT_DOUBLE_EQ(all[19], row.at("recall").at("R@20").get<double>());
  }
  // Re-ranking needs place maps: a thumbnail index, the oracle and a thumbnail recall have none.
  const std::string tiny_idx = (dir / "tiny-idx").string();
  ASSERT_EQ(Proca({"index", "--map", map, "--retrieval", "tiny", "--out", tiny_idx}).code, kExitOk);
  const CliRun rerank_tiny = Proca({"localize", "--map", map, "--dataset", data, "--slice", "3", "--retrieval", "index",
                                    "--index", tiny_idx, "--rerank", "5", "--out", (dir / "rr.txt").string()});
  EXPECT_EQ(rerank_tiny.code, kExitError);
  EXPECT_THAT(rerank_tiny.err, HasSubstr("--rerank needs an index of PROCA place codes; " + tiny_idx + " holds tiny"));
  const CliRun rerank_oracle = Proca({"localize", "--map", map, "--dataset", data, "--slice", "3", "--retrieval",
                                      "oracle", "--rerank", "5", "--out", (dir / "rr.txt").string()});
  EXPECT_EQ(rerank_oracle.code, kExitError);
  EXPECT_THAT(rerank_oracle.err, HasSubstr("--rerank re-ranks a retrieval index's candidates"));
  EXPECT_THAT(Proca({"recall", "--dataset", data, "--slice", "3", "--retrieval", "tiny", "--rerank", "5"}).err,
              HasSubstr("--rerank needs --retrieval proca (tiny keeps no image layout)"));
  EXPECT_FALSE(std::filesystem::exists(dir / "rr.txt"));
  // A second run on an output being written is refused, not mixed in.
  {
    const OutputLock held(LockFileBeside(dir / "locked"), "a test");
    const CliRun second = Proca({"index", "--map", map, "--retrieval", "tiny", "--out", (dir / "locked").string()});
    EXPECT_EQ(second.code, kExitError);
    EXPECT_THAT(second.err, HasSubstr("is being written by another proca run"));
    const CliRun loc2 = Proca({"localize", "--map", map, "--dataset", data, "--slice", "3", "--retrieval", "oracle",
                               "--out", (dir / "locked").string(), "--limit", "1"});
    EXPECT_EQ(loc2.code, kExitError);
    EXPECT_THAT(loc2.err, HasSubstr("is being written by another proca run"));
    // The lock covers a --log shared by runs with other --out.
    const CliRun shared = Proca({"localize", "--map", map, "--dataset", data, "--slice", "3", "--retrieval", "oracle",
                                 "--out", (dir / "other.txt").string(), "--log", (dir / "locked").string(), "--limit",
                                 "1"});
    EXPECT_EQ(shared.code, kExitError);
    EXPECT_THAT(shared.err, HasSubstr("the query log " + (dir / "locked").string() + " is being written"));
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "locked"));
  // The lock files go with their runs, refused or not.
  EXPECT_FALSE(std::filesystem::exists(dir / "locked.lock"));
  EXPECT_FALSE(std::filesystem::exists(dir / "other.txt.lock"));
}

void CheckRerankMapsOnMap(const testing::TempDir& dir, const std::string& data, const std::string& map) {
  const std::string run = (dir / "rr-run").string(), kept = (dir / "rr-kept").string(),
                    computed = (dir / "rr-computed").string();
  // A model of a few iterations: the maps need a place code, not a good one.
  const CliRun t = Proca({"train", "--data", data + "/training", "--out", run, "--iters", "2", "--grid-every", "0"});
  ASSERT_EQ(t.code, kExitOk) << t.err;
  const CliRun k = Proca({"index", "--map", map, "--retrieval", "proca", "--model", run, "--rerank-maps", "--out", kept});
  ASSERT_EQ(k.code, kExitOk) << k.err;
  EXPECT_THAT(k.err, HasSubstr("index: re-ranking maps kept (--rerank-maps)"));
  EXPECT_TRUE(std::filesystem::exists(dir / "rr-kept" / "descriptor" / "rerank-maps.f16"));
  ASSERT_EQ(Proca({"index", "--map", map, "--retrieval", "proca", "--model", run, "--out", computed}).code, kExitOk);
  EXPECT_FALSE(std::filesystem::exists(dir / "rr-computed" / "descriptor" / "rerank-maps.f16"));
  EXPECT_THAT(Proca({"index", "--map", map, "--retrieval", "tiny", "--rerank-maps", "--out",
                     (dir / "rr-tiny").string()}).err,
              HasSubstr("--rerank-maps keeps PROCA place maps; --retrieval tiny has none"));
  // The same re-ranked recall from either index (the kept maps are half
  // floats: a tie could turn, hence one query's slack).
  double r1[2];
  for (int i = 0; i < 2; ++i) {
    const std::string report = (dir / ("rr" + std::to_string(i) + ".json")).string();
    const CliRun r = Proca({"recall", "--index", i == 0 ? kept : computed, "--map", map, "--dataset", data, "--slice",
                            "3", "--rerank", "3", "--ks", "1,5", "--report", report});
    ASSERT_EQ(r.code, kExitOk) << r.err;
    std::ifstream in(report);
    const nlohmann::json j = nlohmann::json::parse(in);
    const nlohmann::json& all = j.at("rows").back();
    r1[i] = all.at("recall").at("R@1").get<double>();
  }
  EXPECT_NEAR(r1[0], r1[1], 100.0 / 16 + 1e-9);
  // localize says where the maps come from.
  for (const std::string& idx : {kept, computed}) {
    const CliRun loc = Proca({"localize", "--map", map, "--dataset", data, "--slice", "3", "--retrieval", "index",
                              "--index", idx, "--rerank", "3", "--rerank-radius", "50", "--limit", "2", "--out",
                              (dir / "rr-poses.txt").string()});
    ASSERT_EQ(loc.code, kExitOk) << loc.err;
    EXPECT_THAT(loc.err, HasSubstr(idx == kept ? "the references' read from the index"
                                               : "each reference's computed from its image"));
    // Each line carries what the re-ranking measured of the candidates it
    // aligned, in their new order: correlations best first.
    // (The tiny world's frames lie metres apart: a wide radius, so that
    // its top 3 are aligned.)
    std::ifstream log(dir / "rr-poses.txt.jsonl");
    int lines = 0;
    for (std::string text; std::getline(log, text); ++lines) {
      const nlohmann::json line = nlohmann::json::parse(text);
      ASSERT_TRUE(line.contains("rerank")) << text;
      const nlohmann::json& rr = line.at("rerank");
      ASSERT_EQ(rr.size(), line.at("candidates").size());
      double last = 2;
      for (const nlohmann::json& m : rr) {
        if (m.is_null()) continue;
        const double c = m.at("correlation").get<double>();
        EXPECT_LE(c, last + 1e-12);
        EXPECT_LE(std::abs(m.at("shift").get<double>()), 0.5);
        last = c;
      }
      EXPECT_LT(last, 2) << "none aligned: " << text;
    }
    EXPECT_EQ(lines, 2);
    std::filesystem::remove(dir / "rr-poses.txt");
    std::filesystem::remove(dir / "rr-poses.txt.jsonl");
  }
}

// Localize against the map with one query image broken: the log, resuming,
// refusing other settings, copy mode. Returns the refine poses' file.
void CheckLocalizeOnMap(const testing::TempDir& dir, const std::string& data, const std::string& map,
                        std::string* poses_file) {
  // Localize the slice's queries against it; one query image is broken.
  const std::string poses = (dir / "poses.txt").string();
  *poses_file = poses;
  std::ifstream list(dir / "d/slice3/test-images-slice3.txt");
  std::string broken;
  std::getline(list, broken);
  std::filesystem::copy_file(dir / "d/slice3/query" / broken, dir / "saved.jpg");
  dir.Write("d/slice3/query/" + broken, "garbage");
  const std::vector<std::string> localize = {"localize", "--map", map, "--dataset", data, "--slice", "3",
                                             "--retrieval", "oracle", "--out", poses, "--limit", "6"};
  const CliRun loc = Proca(localize);
  ASSERT_EQ(loc.code, kExitOk) << loc.err;
  EXPECT_THAT(loc.err, HasSubstr("localize: 6 queries: 1 failed"));
  EXPECT_THAT(loc.err, HasSubstr("within (0.25 m, 2°)"));
  EXPECT_THAT(loc.out, HasSubstr("wrote 5 poses to " + poses));
  std::ifstream jsonl(poses + ".jsonl");
  std::string first;
  std::getline(jsonl, first);
  EXPECT_THAT(first, HasSubstr("\"status\":\"failed\""));
  EXPECT_THAT(first, HasSubstr("cannot read the query image"));
  // Every refined pose carries its uncertainty, in the log and in the
  // per-query table beside the submission; the failed query's row is marked.
  int lines = 0, refined = 0, with_std = 0;
  {
    std::ifstream log(poses + ".jsonl");
    for (std::string text; std::getline(log, text);) {
      const nlohmann::json line = nlohmann::json::parse(text);
      ++lines;
      refined += line["status"] == "refined";
      with_std += line.contains("position_std_m");
    }
  }
  EXPECT_EQ(lines, 6);
  ASSERT_GE(refined, 1);
  EXPECT_EQ(with_std, refined);  // fallbacks have none
  EXPECT_THAT(loc.err, HasSubstr("localize: covariance of " + std::to_string(refined) +
                                 " refined poses: true centre within 1/2/3 sigma of"));
  std::ifstream table(poses + ".poses.csv");
  std::vector<std::string> rows;
  for (std::string row; std::getline(table, row);) rows.push_back(row);
  ASSERT_EQ(rows.size(), 7u);
  EXPECT_THAT(rows[0], HasSubstr("name,status,qw,"));
  EXPECT_THAT(rows[1], HasSubstr(broken + ",failed" + std::string(18, ',')));
  // A refined row has every field but the last six (a map from known poses
  // has no place on the globe); a fallback row has no uncertainty.
  int refined_rows = 0;
  for (std::size_t k = 2; k < rows.size(); ++k) {
    const std::string& row = rows[k];
    ASSERT_GE(row.size(), 6u);
    EXPECT_EQ(row.substr(row.size() - 6), ",,,,,,") << row;
    if (row.find(",refined,") != std::string::npos) {
      ++refined_rows;
      EXPECT_THAT(row.substr(0, row.size() - 6), ::testing::Not(HasSubstr(",,"))) << row;
    } else {
      EXPECT_THAT(row, HasSubstr(",fallback,")) << row;
      EXPECT_THAT(row, HasSubstr(",,,,,")) << row;
    }
  }
  EXPECT_EQ(refined_rows, refined);
  // The map and these poses exported for other tools: kapture (read back
  // by the command itself) and a pose list filtered by inliers.
  const CliRun kapture = Proca({"export", "--map", map, "--poses", poses, "--dataset", data, "--slice", "3",
                                "--format", "kapture", "--out", (dir / "kapture").string()});
  ASSERT_EQ(kapture.code, kExitOk) << kapture.err;
  EXPECT_THAT(kapture.out, HasSubstr("exported 16 reference images"));
  EXPECT_THAT(kapture.out, HasSubstr("and 5 localized queries as kapture"));
  const std::string exported_query = rows[2].substr(0, rows[2].find(','));  // any query with a pose
  EXPECT_TRUE(std::filesystem::exists(dir / "kapture/sensors/records_data/query" / exported_query));
  const CliRun listed = Proca({"export", "--map", map, "--poses", poses, "--dataset", data, "--slice", "3", "--format",
                               "list", "--min-inliers", "1000000", "--out", (dir / "list").string()});
  ASSERT_EQ(listed.code, kExitOk) << listed.err;
  EXPECT_THAT(listed.out, HasSubstr("and 0 localized queries as list"));
  const CliRun again_export = Proca({"export", "--map", map, "--format", "list", "--out", (dir / "list").string()});
  EXPECT_EQ(again_export.code, kExitError);
  EXPECT_THAT(again_export.err, HasSubstr("exists; export into a new folder"));
  // A re-run resumes: nothing is localized again, the same poses come out.
  const CliRun again_loc = Proca(localize);
  EXPECT_THAT(again_loc.err, HasSubstr("resuming, 6 queries done earlier"));
  EXPECT_THAT(again_loc.out, HasSubstr("wrote 5 poses"));
  // Resuming with other settings is refused rather than mixing two runs.
  std::vector<std::string> other = localize;
  other.insert(other.end(), {"--top-k", "3"});
  const CliRun mixed = Proca(other);
  EXPECT_EQ(mixed.code, kExitError);
  EXPECT_THAT(mixed.err, HasSubstr("was written by a run with other settings: top_k 10 (now 3)"));
  // So is any other setting the poses depend on, and a log without its settings record.
  other = localize;
  other.insert(other.end(), {"--ransac-px", "4", "--max-features", "1000"});
  const CliRun mixed2 = Proca(other);
  EXPECT_EQ(mixed2.code, kExitError);
  EXPECT_THAT(mixed2.err, HasSubstr("pose.max_error_px 8.0 (now 4.0), sift.max_features 2048 (now 1000)"));
  std::filesystem::copy_file(poses + ".jsonl", dir / "old.jsonl");
  other = localize;
  other.insert(other.end(), {"--log", (dir / "old.jsonl").string()});
  const CliRun unrecorded = Proca(other);
  EXPECT_EQ(unrecorded.code, kExitError);
  EXPECT_THAT(unrecorded.err, HasSubstr("has no readable settings record"));
  // Copy mode: the top-1 reference pose for every query, broken ones too.
  const CliRun copy = Proca({"localize", "--map", map, "--dataset", data, "--slice", "3", "--retrieval", "oracle",
                             "--mode", "copy", "--out", (dir / "copy.txt").string(), "--limit", "6"});
  EXPECT_EQ(copy.code, kExitOk) << copy.err;
  EXPECT_THAT(copy.err, HasSubstr("6 copied"));
  // --no-fallback leaves the copied top-1 poses of unrefined queries out of
  // the submission; the table still lists them as fallbacks.
  const std::string strict = (dir / "strict.txt").string();
  const CliRun no_fallback = Proca({"localize", "--map", map, "--dataset", data, "--slice", "3", "--retrieval",
                                    "oracle", "--min-inliers", "100000", "--no-fallback", "--out", strict, "--limit",
                                    "3"});
  EXPECT_EQ(no_fallback.code, kExitOk) << no_fallback.err;
  EXPECT_THAT(no_fallback.err, HasSubstr("1 failed, 2 fallback"));
  EXPECT_THAT(no_fallback.out, HasSubstr("wrote 0 poses"));
  std::ifstream strict_table(strict + ".poses.csv");
  const std::string strict_rows((std::istreambuf_iterator<char>(strict_table)), std::istreambuf_iterator<char>());
  EXPECT_THAT(strict_rows, HasSubstr(",fallback,"));
}

// --sequence: queries in time order, each one's candidates near where the
// ones before it put the vehicle. A blank frame in the middle of a
// traversal, which no retrieval or matching can place, gets the pose the
// motion predicts; a re-run resumes with the same poses.
// The sixth c1 frame of the earliest traversal (names carry the time).
namespace {

std::string BlankFrame(const testing::TempDir& dir) {
  std::ifstream list(dir / "d/slice3/test-images-slice3.txt");
  std::string blank;
  for (std::string name; std::getline(list, name);) {
    if (name.rfind("img_00005_c1_", 0) == 0 && (blank.empty() || name < blank)) blank = name;
  }
  return blank;
}

// The log line of `name` in a localize log; null when it has none.
nlohmann::json LogLine(const std::string& log, const std::string& name, int* lines = nullptr, int* with = nullptr,
                       const std::string& field = "") {
  std::ifstream in(log);
  nlohmann::json found;
  for (std::string text; std::getline(in, text);) {
    const nlohmann::json line = nlohmann::json::parse(text);
    if (lines != nullptr) ++*lines;
    if (with != nullptr) *with += line.contains(field);
    if (line["name"] == name) found = line;
  }
  return found;
}

}  // namespace

// --provided-model: a slice laid out as CMU-Seasons distributes it, its
// own COLMAP model (here the map's triangulation, converted to text by
// COLMAP, its image names under a folder) and database<N>.db, read into a
// map without COLMAP; the same queries localize exactly as on the map.
void CheckProvidedModel(const testing::TempDir& dir, const std::string& data, const std::string& map) {
  namespace fs = std::filesystem;
  const fs::path slice = dir / "d/slice3";
  fs::create_directories(slice / "sparse");
  const std::string convert = "colmap model_converter --input_path " + (fs::path(map) / "colmap/sparse").string() +
                              " --output_path " + (slice / "sparse").string() + " --output_type TXT > /dev/null 2>&1";
  ASSERT_EQ(std::system(convert.c_str()), 0) << convert;
  {
    std::ifstream in(slice / "sparse/images.txt");
    std::string text, line;
    bool image_line = true;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') {
        text += line + "\n";
        continue;
      }
      if (image_line) {
        const std::size_t name = line.rfind(' ');
        line = line.substr(0, name + 1) + "database/" + line.substr(name + 1);
      }
      text += line + "\n";
      image_line = !image_line;
    }
    dir.Write("d/slice3/sparse/images.txt", text);
  }
  fs::copy_file(fs::path(map) / "colmap/database.db", slice / "database3.db");
  const std::string provided = (dir / "provided").string();
  const CliRun built = Proca({"map", "--dataset", data, "--slice", "3", "--provided-model", "--out", provided});
  ASSERT_EQ(built.code, kExitOk) << built.err;
  EXPECT_THAT(built.err, HasSubstr("map [1/1] store"));
  const CliRun a = Proca({"map", "--stats", map}), b = Proca({"map", "--stats", provided});
  EXPECT_EQ(a.out.substr(a.out.find(": ")), b.out.substr(b.out.find(": ")));  // images, points, tracks, errors
  const auto summary = [&](const std::string& m, const std::string& out) {
    const CliRun r = Proca({"localize", "--map", m, "--dataset", data, "--slice", "3", "--retrieval", "oracle",
                            "--limit", "8", "--out", (dir / out).string()});
    EXPECT_EQ(r.code, kExitOk) << r.err;
    return r.err.substr(r.err.find("localize: All ("));
  };
  EXPECT_EQ(summary(map, "on-map.txt").substr(0, 80), summary(provided, "on-provided.txt").substr(0, 80));
  // A model image that is not a reference image of the slice is refused.
  fs::copy_file(slice / "sparse/images.txt", dir / "images-provided.txt");
  dir.Write("d/slice3/sparse/images.txt", "1 1 0 0 0 0 0 0 1 elsewhere.jpg\n\n");
  const CliRun stranger = Proca({"map", "--dataset", data, "--slice", "3", "--provided-model", "--out",
                                 (dir / "stranger").string()});
  EXPECT_EQ(stranger.code, kExitError);
  EXPECT_THAT(stranger.err, HasSubstr("elsewhere.jpg, which is not a reference image"));
  // A database with one image's keypoints deleted: the error names it.
  fs::copy_file(dir / "images-provided.txt", slice / "sparse/images.txt", fs::copy_options::overwrite_existing);
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((slice / "database3.db").c_str(), &db), SQLITE_OK);
    EXPECT_EQ(sqlite3_exec(db, "DELETE FROM keypoints WHERE image_id = 2", nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
  }
  const CliRun no_keypoints = Proca({"map", "--dataset", data, "--slice", "3", "--provided-model", "--out",
                                     (dir / "no-keypoints").string()});
  EXPECT_EQ(no_keypoints.code, kExitError);
  EXPECT_THAT(no_keypoints.err, HasSubstr((slice / "database3.db").string() + ": keypoints of "));
  fs::remove(slice / "database3.db");
  const CliRun no_db = Proca({"map", "--dataset", data, "--slice", "3", "--provided-model", "--out",
                              (dir / "no-db").string()});
  EXPECT_EQ(no_db.code, kExitError);
  EXPECT_THAT(no_db.err, HasSubstr("database3.db: provided COLMAP database not found"));
  EXPECT_FALSE(fs::exists(dir / "no-db"));  // refused before the map folder is made
}

// --prior FILE: each query's candidates within the radius of its prior
// (here the oracle's ranking, so the candidates are the right ones when the
// circle holds them). Priors at the true centres take their candidates
// from the prior; a
// prior where nothing is mapped falls back to the whole map; a bad line is
// refused with its line; WGS84 priors need a geo-referenced map.
void CheckPriorsOnMap(const testing::TempDir& dir, const std::string& data, const std::string& map) {
  std::string priors, first;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "d/slice3/camera-poses")) {
    std::ifstream in(entry.path());
    for (std::string name, qw, qx, qy, qz, x, y, z; in >> name >> qw >> qx >> qy >> qz >> x >> y >> z;) {
      priors += name + " " + x + " " + y + " " + z + "\n";
    }
  }
  std::ifstream list(dir / "d/slice3/test-images-slice3.txt");
  std::getline(list, first);
  priors += "# the first query's prior is 300 m up, where no reference camera is\n";
  dir.Write("priors.txt", "some/folder/" + first + " 0 0 300 5\n" + priors);
  const std::string out = (dir / "priors-poses.txt").string();
  const std::vector<std::string> localize = {"localize",   "--map",  map,      "--dataset", data, "--slice",
                                             "3",          "--retrieval", "oracle", "--limit",   "4",  "--prior",
                                             (dir / "priors.txt").string(), "--prior-radius", "15", "--out", out};
  // A name given twice is refused.
  const CliRun twice = Proca(localize);
  EXPECT_EQ(twice.code, kExitError);
  EXPECT_THAT(twice.err, HasSubstr("a second prior for " + first));
  dir.Write("priors.txt", "some/folder/" + first + " 0 0 300 5\n" + [&] {
    std::string rest;
    std::istringstream lines(priors);
    for (std::string l; std::getline(lines, l);) {
      if (l.rfind(first + " ", 0) != 0) rest += l + "\n";
    }
    return rest;
  }());
  const CliRun run = Proca(localize);
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_THAT(run.err, HasSubstr("position priors for 4 of 4 queries"));
  int lines = 0, from_prior = 0;
  std::ifstream log(out + ".jsonl");
  for (std::string text; std::getline(log, text);) {
    const nlohmann::json line = nlohmann::json::parse(text);
    ++lines;
    ASSERT_TRUE(line.contains("prior")) << text;
    EXPECT_EQ(line["prior"]["from"], "file");
    if (line["name"] == first) {
      EXPECT_EQ(line["candidates_from"], "global") << text;  // nothing mapped near it
      continue;
    }
    ++from_prior;
    EXPECT_EQ(line["candidates_from"], "prior") << text;
    EXPECT_DOUBLE_EQ(line["prior"]["radius_m"].get<double>(), 15.0);
    // The traversal's first frames: the circle holds fewer reference
    // images than the oracle's top 10 (the tiny map has 8 frames). They
    // are hard queries (one sees little but sky), so no status is asked.
    EXPECT_GE(line["candidates"].size(), 1u);
    EXPECT_LT(line["candidates"].size(), 10u) << text;
  }
  EXPECT_EQ(lines, 4);
  EXPECT_EQ(from_prior, 3);
  dir.Write("bad-priors.txt", first + " 1 2\n");
  const CliRun bad = Proca({"localize", "--map", map, "--dataset", data, "--slice", "3", "--retrieval", "exhaustive",
                            "--prior", (dir / "bad-priors.txt").string(), "--out", (dir / "bad.txt").string()});
  EXPECT_EQ(bad.code, kExitError);
  EXPECT_THAT(bad.err, HasSubstr((dir / "bad-priors.txt").string() + ":1:"));
  const CliRun unplaced =
      Proca({"localize", "--map", map, "--dataset", data, "--slice", "3", "--retrieval", "exhaustive", "--prior",
             (dir / "priors.txt").string(), "--prior-wgs84", "--out", (dir / "bad.txt").string()});
  EXPECT_EQ(unplaced.code, kExitError);
  EXPECT_THAT(unplaced.err, HasSubstr("WGS84 priors need a geo-referenced map"));
}

void CheckSequenceOnMap(const testing::TempDir& dir, const std::string& data, const std::string& map) {
  const std::string blank = BlankFrame(dir);
  ASSERT_FALSE(blank.empty());
  synth::WriteGrayImage(dir / "d/slice3/query" / blank, 256, 192, std::vector<std::uint8_t>(256 * 192, 128));
  const std::string out = (dir / "sequence.txt").string();
  const std::vector<std::string> sequence = {"localize", "--map",      map,          "--dataset", data, "--slice", "3",
                                             "--retrieval", "exhaustive", "--sequence", "--out",     out};
  const CliRun run = Proca(sequence);
  ASSERT_EQ(run.code, kExitOk) << run.err;
  int with_prior = 0, lines = 0;
  const nlohmann::json blank_line = LogLine(out + ".jsonl", blank, &lines, &with_prior, "prior");
  EXPECT_EQ(lines, 60);
  EXPECT_GT(with_prior, 40);  // all but each traversal's first frame, give or take a failure
  ASSERT_TRUE(blank_line.is_object());
  EXPECT_EQ(blank_line["status"], "predicted") << blank_line.dump();
  EXPECT_EQ(blank_line["candidates_from"], "motion");
  EXPECT_LT(blank_line["position_error_m"].get<double>(), 2.0);
  EXPECT_LT(blank_line["rotation_error_deg"].get<double>(), 5.0);
  const CliRun again = Proca(sequence);
  EXPECT_THAT(again.err, HasSubstr("resuming, 60 queries done earlier"));
  // Names without a time cannot be put in order.
  dir.Write("list.txt", "frame1.jpg PINHOLE 256 192 200 200 128 96\n");
  const CliRun untimed = Proca({"localize", "--map", map, "--queries", (dir / "list.txt").string(), "--query-images",
                                (dir / "d/slice3/query").string(), "--retrieval", "exhaustive", "--sequence", "--out",
                                (dir / "untimed.txt").string()});
  EXPECT_EQ(untimed.code, kExitError);
  EXPECT_THAT(untimed.err, HasSubstr("frame1.jpg has none"));
}

// --rig: the cameras of a frame together. The blank c1 frame above takes
// its pose from its c0 partner's matches through the rig measured on the
// map; a rig file with a broken line is refused with the line.
void CheckRigOnMap(const testing::TempDir& dir, const std::string& data, const std::string& map) {
  const std::string blank = BlankFrame(dir);
  const std::string out = (dir / "rig.txt").string();
  const CliRun run = Proca({"localize", "--map", map, "--dataset", data, "--slice", "3", "--retrieval", "exhaustive",
                            "--sequence", "--rig", "--out", out});
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_THAT(run.err, HasSubstr("localize: rig of c0, c1 (measured on 8 map frames)"));
  int lines = 0, with_rig = 0;
  const nlohmann::json blank_line = LogLine(out + ".jsonl", blank, &lines, &with_rig, "rig");
  EXPECT_EQ(lines, 60);
  EXPECT_GE(with_rig, 1);
  EXPECT_EQ(blank_line["status"], "rig") << blank_line.dump();
  EXPECT_LT(blank_line["position_error_m"].get<double>(), 0.5);
  EXPECT_LT(blank_line["rotation_error_deg"].get<double>(), 2.0);
  EXPECT_EQ(blank_line["rig"]["inliers_per_camera"][blank], 0);
  const std::string rig_file = dir.Write("rig-file.txt", "c0 1 0 0 0 0 0 0\nc1 1 0 0 0 0.7 0\n").string();
  const CliRun bad = Proca({"localize", "--map", map, "--dataset", data, "--slice", "3", "--retrieval", "exhaustive",
                            "--rig-file", rig_file, "--out", (dir / "bad-rig.txt").string()});
  EXPECT_EQ(bad.code, kExitError);
  EXPECT_THAT(bad.err, HasSubstr(rig_file + ":2: expected 8 fields"));
  const CliRun copy = Proca({"localize", "--map", map, "--dataset", data, "--slice", "3", "--retrieval", "oracle",
                             "--mode", "copy", "--rig", "--out", (dir / "copy-rig.txt").string()});
  EXPECT_EQ(copy.code, kExitError);
  EXPECT_THAT(copy.err, HasSubstr("--rig needs --mode refine"));
}

// The COLMAP peer on the same queries, then every pose file in one table.
void CheckPeerAndEvalOnMap(const testing::TempDir& dir, const std::string& data, const std::string& map,
                           const std::string& poses) {
  // The COLMAP peer on the same queries (its own tree, matching, registrator).
  const std::string peer = (dir / "colmap.txt").string();
  const CliRun colmap = Proca({"baseline", "colmap", "--map", map, "--dataset", data, "--slice", "3", "--out", peer,
                               "--limit", "6", "--visual-words", "256", "--report", (dir / "colmap.json").string()});
  ASSERT_EQ(colmap.code, kExitOk) << colmap.err << colmap.out;
  EXPECT_THAT(colmap.err, HasSubstr("of 6 queries registered"));
  EXPECT_TRUE(std::filesystem::exists(peer));
  EXPECT_TRUE(std::filesystem::exists(dir / "colmap.txt.colmap/logs/registration.log"));

  // Both pose files side by side; the queries not localized count as failures.
  const CliRun eval = Proca({"eval", "--poses", poses, "--poses", (dir / "copy.txt").string(), "--poses", peer,
                             "--label", "refine", "--label", "copy", "--label", "colmap", "--dataset", data, "--out",
                             (dir / "tables").string()});
  ASSERT_EQ(eval.code, kExitOk) << eval.err;
  EXPECT_THAT(eval.out, HasSubstr("### Table I: by condition"));
  EXPECT_THAT(eval.out, HasSubstr("| refine |"));
  EXPECT_THAT(eval.out, HasSubstr("| copy |"));
  EXPECT_THAT(eval.out, HasSubstr("| colmap |"));
  EXPECT_THAT(eval.out, HasSubstr("| Urban |"));
  for (const char* ext : {".md", ".csv", ".json"}) EXPECT_TRUE(std::filesystem::exists(dir / ("tables" + std::string(ext))));
  // The cumulative position curves: one figure for all queries and one per
  // area with queries (the tiny preset has an urban and a park slice, no
  // suburban one), the points in the JSON, non-decreasing.
  EXPECT_TRUE(std::filesystem::exists(dir / "tables-curve-all.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "tables-curve-urban.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "tables-curve-park.png"));
  EXPECT_FALSE(std::filesystem::exists(dir / "tables-curve-suburban.png"));
  std::ifstream tables_json(dir / "tables.json");
  const nlohmann::json curves = nlohmann::json::parse(tables_json).at("position_curve");
  EXPECT_EQ(curves.at("thresholds_m").size(), 84u);
  ASSERT_EQ(curves.at("methods").size(), 3u);
  for (const nlohmann::json& m : curves.at("methods")) {
    const std::vector<double> all = m.at("groups").at("All").get<std::vector<double>>();
    ASSERT_EQ(all.size(), 84u);
    EXPECT_TRUE(std::is_sorted(all.begin(), all.end())) << m.at("method");
  }
  EXPECT_EQ(curves.at("figures").size(), 3u);
  const CliRun bad_labels = Proca({"eval", "--poses", poses, "--label", "a", "--label", "b", "--dataset", data});
  EXPECT_EQ(bad_labels.code, kExitError);
  EXPECT_THAT(bad_labels.err, HasSubstr("--label must be given once per --poses"));
}

void CheckInputsAtEntryOnMap(const TempDir& dir, const std::string& data, const std::string& map) {
  namespace fs = std::filesystem;
  const std::vector<std::string> slice = {"--map", map, "--dataset", data, "--slice", "3", "--retrieval", "oracle"};
  const auto localize = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"localize"};
    args.insert(args.end(), slice.begin(), slice.end());
    args.insert(args.end(), extra.begin(), extra.end());
    return Proca(args);
  };
  const std::string out = (dir / "entry.txt").string();
  // Lengths beyond 10,000 km: a prior's coordinate or height (PCL aborted on it), an origin's height.
  const fs::path far = dir.Write("far-priors.txt", "img_00000_c0_1283358079747625us.jpg 1e39 0 0\n");
  CliRun r = localize({"--prior", far.string(), "--out", out});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr(far.string() + ":1: x must be within 10,000 km"));
  const fs::path high = dir.Write("high-priors.txt", "img_00000_c0_1283358079747625us.jpg 40.44 -79.99 -1e300\n");
  r = localize({"--prior", high.string(), "--prior-wgs84", "--out", out});
  EXPECT_EQ(r.code, kExitError);  // (this map has no origin yet: refused either way, never an abort)
  r = Proca({"map", "--dataset", data, "--slice", "3", "--out", (dir / "far-map").string(), "--origin", "40", "-79",
             "1e39"});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr("--origin: ENU origin must be"));
  const fs::path rig = dir.Write("far-rig.txt", "c0 1 0 0 0 0 0 0\nc1 1 0 0 0 1e300 0 0\n");
  r = localize({"--rig", "--rig-file", rig.string(), "--out", out});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr(rig.string() + ":2: tx must be within 10,000 km"));
  // Unsigned options refuse a sign instead of wrapping.
  for (const char* bad : {"--limit=-1", "--seed=-1"}) {
    r = localize({bad, "--out", out});
    EXPECT_EQ(r.code, kExitUsage) << bad;
    EXPECT_THAT(r.err, HasSubstr("must be a whole number from 0")) << bad;
  }
  // A name that is not UTF-8 is refused with its file and line.
  const fs::path list = dir.Write("bad-names.txt", "\xff\xfe.jpg PINHOLE 256 192 200 200 128 96\n");
  r = Proca({"localize", "--map", map, "--queries", list.string(), "--query-images", data, "--out", out});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr(list.string() + ":1: the name is not valid UTF-8"));
  EXPECT_THAT(r.err, ::testing::Not(HasSubstr("internal error")));
  // An index manifest's unknown search type is named as such.
  const std::string idx = (dir / "entry-idx").string();
  ASSERT_EQ(Proca({"index", "--map", map, "--retrieval", "tiny", "--out", idx}).code, kExitOk);
  {
    std::ifstream in(fs::path(idx) / "manifest.json");
    nlohmann::json j = nlohmann::json::parse(in);
    j["search"]["type"] = "annoy";
    dir.Write("entry-idx/manifest.json", j.dump());
  }
  r = Proca({"localize", "--map", map, "--dataset", data, "--slice", "3", "--retrieval", "index", "--index", idx,
             "--out", out});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr("search type \"annoy\" is not one of flat, flat16, hnsw, ivfpq"));
  {
    std::ifstream in(fs::path(idx) / "manifest.json");
    nlohmann::json j = nlohmann::json::parse(in);
    j["search"]["type"] = "flat";
    j["images"][0]["camera"] = "c9";
    dir.Write("entry-idx/manifest.json", j.dump());
  }
  r = Proca({"localize", "--map", map, "--dataset", data, "--slice", "3", "--retrieval", "index", "--index", idx,
             "--out", out});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr("the camera \"c9\", the map \"c"));
  // index checks every reference image whole, naming a cut-short one.
  const fs::path refs = dir / "refs";
  fs::copy(fs::path(data) / "slice3" / "database", refs, fs::copy_options::recursive);
  const fs::path cut = fs::directory_iterator(refs)->path();
  fs::resize_file(cut, fs::file_size(cut) / 2);
  r = Proca({"index", "--map", map, "--images", refs.string(), "--retrieval", "tiny", "--out",
             (dir / "cut-idx").string()});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr(cut.string() + ": image file is cut short"));
  EXPECT_FALSE(fs::exists(dir / "cut-idx"));
  // A query list with folders (the original CMU layout): export takes
  // localize's submission, whose names are written without them.
  const std::string first = fs::directory_iterator(fs::path(data) / "slice3" / "query")->path().filename().string();
  const fs::path folder_list = dir.Write("folder-list.txt", "query/" + first + " PINHOLE 256 192 217.2475 216.515 131.485 105.01\n");
  const std::string folder_out = (dir / "folder.txt").string();
  r = Proca({"localize", "--map", map, "--queries", folder_list.string(), "--query-images",
             (fs::path(data) / "slice3").string(), "--retrieval", "exhaustive", "--out", folder_out});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  r = Proca({"export", "--map", map, "--poses", folder_out, "--queries", folder_list.string(), "--query-images",
             (fs::path(data) / "slice3").string(), "--format", "list", "--out", (dir / "folder-export").string()});
  EXPECT_EQ(r.code, kExitOk) << r.err;
  // The query's intrinsics changed in the list: a resume localizes it again.
  dir.Write("folder-list.txt", "query/" + first + " PINHOLE 256 192 230 230 131.485 105.01\n");
  r = Proca({"localize", "--map", map, "--queries", folder_list.string(), "--query-images",
             (fs::path(data) / "slice3").string(), "--retrieval", "exhaustive", "--out", folder_out});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_THAT(r.err, HasSubstr("1 queries done earlier are localized again: their inputs changed"));
  // export's filters with the log of another run (one query of two) refuse
  // instead of dropping the other.
  const std::string two = (dir / "two.txt").string();
  ASSERT_EQ(localize({"--limit", "2", "--out", two}).code, kExitOk);
  r = Proca({"export", "--map", map, "--poses", two, "--log", folder_out + ".jsonl", "--min-inliers", "1",
             "--dataset", data, "--slice", "3", "--format", "list", "--out", (dir / "two-export").string()});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr("is it the log of another run?"));
  EXPECT_FALSE(fs::exists(dir / "two-export"));
  // A GPS altitude beyond 10,000 km is refused on its line, before COLMAP.
  const fs::path gps = dir.Write("far-gps.txt", first + " 40.44 -79.99 1e39\n");
  r = Proca({"map", "--images", (fs::path(data) / "slice3" / "query").string(), "--gps", gps.string(), "--intrinsics",
             data + "/intrinsics.txt", "--out", (dir / "gps-map").string()});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr(gps.string() + ":1: altitude must be within 10,000 km"));
  // Ground truth cut short: eval refuses the slice instead of scoring fewer queries.
  const fs::path gt = dir / "gt";
  fs::copy(data, gt, fs::copy_options::recursive);
  const fs::path poses_dir = gt / "slice3" / "camera-poses";
  const fs::path one = fs::directory_iterator(poses_dir)->path();
  {
    std::ifstream in(one);
    std::string first_line;
    std::getline(in, first_line);
    std::ofstream(one) << first_line << "\n";
  }
  r = Proca({"eval", "--poses", folder_out, "--dataset", gt.string()});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_THAT(r.err, HasSubstr("have no ground truth (first: "));
}

}  // namespace proca::testing
