// The end-to-end test: `proca demo` on the tiny preset — synth, maps,
// a short training of PROCA and its ablations, indexes, localization in
// both modes, the COLMAP peer, the tables, figures and index.html — then a
// re-run that must reuse every stage.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <regex>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "dataset/pose_list_io.h"
#include "eval/map_view.h"
#include "mapping/map_builder.h"
#include "mapping/map_store.h"
#include "pipeline/cli.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using nlohmann::json;

int Proca(std::vector<std::string> args, std::string* out, std::string* err) {
  args.insert(args.begin(), "proca");
  std::ostringstream o, e;
  const int code = RunCli(args, o, e);
  *out = o.str();
  *err = e.str();
  return code;
}

// Share within (0.5 m, 5°) of `method` in the Table I column `group`.
double Medium(const json& tables, const std::string& method, const std::string& group) {
  for (const json& m : tables["methods"]) {
    if (m["method"] != method) continue;
    for (const json& g : m["tables"]["Table I: by condition"]) {
      if (g["group"] == group) return g["within"][1].get<double>();
    }
  }
  ADD_FAILURE() << "no row " << method << " / " << group;
  return -1;
}

TEST(DemoTest, TinyPresetEndToEndThenReusesEveryStage) {
  testing::TempDir dir;
  const fs::path demo = dir / "demo";
  // Seed 4, not the README's 1: the suite must not pass only on the world
  // the defaults were tuned on. --ablations, so every variant's path runs.
  // --proca-input 256: the tiny preset's images are 256 px wide; the
  // default 640 px (chosen for small) codes them upsampled 2.5 times, and
  // the same demo took 267 s so, 170 s at 256.
  const std::vector<std::string> args = {"demo", "--ablations", "--seed", "4", "--preset", "tiny", "--out", demo.string(),
                                         "--iters",        "40",             "--ablation-iters", "20",
                                         "--proca-input",  "256",
                                         "--query-stride", "1",              "--colmap-words", "256"};
  std::string out, err;
  ASSERT_EQ(Proca(args, &out, &err), 0) << err;
  EXPECT_THAT(out, HasSubstr("### Table I: by condition"));
  EXPECT_THAT(out, HasSubstr("Report: " + (demo / "report" / "index.html").string()));
  EXPECT_THAT(out, ::testing::ContainsRegex("PROCA translations \\(training images\\): weather [0-9]+ %"));

  std::ifstream in(demo / "report" / "tables.json");
  const json tables = json::parse(in);
  // 4 PROCA variants and DenseVLAD, refine and copy; PROCA and All codes
  // also without re-ranking; PROCA, All codes and DenseVLAD with --sequence --rig.
  ASSERT_EQ(tables["methods"].size(), 17u);
  EXPECT_GE(Medium(tables, "PROCA + refine, no re-ranking", "All"), 0);
  EXPECT_GE(Medium(tables, "All codes + place term (pair), copy, no re-ranking", "All"), 0);
  EXPECT_GE(Medium(tables, "All codes + place term (pair) + refine, rig + sequence", "All"), 0);
  EXPECT_EQ(tables["queries"], 120);
  // The fine stage must earn its keep where appearance matches the map.
  for (const char* m : {"PROCA", "DenseVLAD"}) {
    EXPECT_GT(Medium(tables, std::string(m) + " + refine", "Sunny"), Medium(tables, std::string(m) + ", copy", "Sunny"))
        << m;
  }
  // PROCA-all's indexes code with its run and the recoloured member's.
  int pair_indexes = 0;
  for (const auto& e : fs::directory_iterator(demo / "indexes")) {
    if (!e.is_directory() || e.path().filename().string().rfind("proca-all-slice", 0) != 0) continue;
    std::ifstream d(e.path() / "descriptor" / "descriptor.json");
    const json more = json::parse(d).value("more_checkpoints", json::array());
    ASSERT_EQ(more.size(), 1u) << e.path();
    EXPECT_THAT(more[0]["checkpoint"].get<std::string>(), HasSubstr((demo / "runs" / "all-recolour").string()));
    ++pair_indexes;
  }
  EXPECT_GT(pair_indexes, 0);
  std::ifstream peer_in(demo / "report" / "colmap-tables.json");
  const json peer = json::parse(peer_in);
  ASSERT_EQ(peer["methods"].size(), 4u);  // COLMAP, PROCA, PROCA-all, DenseVLAD
  EXPECT_EQ(peer["methods"][0]["method"], "COLMAP (vocab tree + image_registrator)");
  EXPECT_GT(peer["methods"][0]["submitted"].get<int>(), 0);

  std::ifstream page_in(demo / "report" / "index.html");
  std::stringstream page;
  page << page_in.rdbuf();
  for (const char* s : {"Table I: by condition", "Table III: by foliage", "The COLMAP peer", "Time per query",
                        "similarity.png", "pairs.png", "translations.png", "translation-check.png"}) {
    EXPECT_THAT(page.str(), HasSubstr(s));
  }
  for (const char* f : {"similarity.png", "pairs.png", "translations.png", "translation-check.png"}) {
    EXPECT_GT(fs::file_size(demo / "report" / f), 1000u) << f;
  }

  // The 3D view: every slice's map and the refine and rig + sequence rows
  // of PROCA, All codes and DenseVLAD, drawn whole in a real browser (the
  // demo leaves it out without three.js, which install-deps.sh installs).
  const bool three_js = fs::is_regular_file(ThreeJsFolder() / "three.min.js");
  ASSERT_EQ(fs::is_regular_file(demo / "report" / "view" / "index.html"), three_js);
  EXPECT_EQ(page.str().find("view/index.html") != std::string::npos, three_js);
  std::size_t points = 0, cameras = 0, queries = 0;
  for (const auto& e : fs::directory_iterator(demo / "maps")) {
    if (!e.is_directory()) continue;
    const ReferenceMap m = LoadReferenceMap(MapStoreOf(e.path()));
    points += m.points.size();
    cameras += m.images.size();
  }
  const std::regex viewed("(proca-full|proca-all|densevlad)-(refine|rig-sequence)-slice[0-9]+\\.txt");
  for (const auto& e : fs::directory_iterator(demo / "poses")) {
    if (std::regex_match(e.path().filename().string(), viewed)) queries += ReadSubmission(e.path()).size();
  }
  ASSERT_LT(points, MapViewOptions{}.max_points);  // so the view draws them all
  const std::string check = "bash " PROCA_VIEW_BROWSER_CHECK " " + (demo / "report" / "view" / "index.html").string() +
                            " " + std::to_string(points) + " " + std::to_string(cameras) + " " +
                            std::to_string(queries) + " " + (dir / "view.png").string();
  const int status = three_js ? std::system(check.c_str()) : 77 << 8;
  ASSERT_TRUE(WIFEXITED(status)) << check;
  if (WEXITSTATUS(status) == 77) {
    std::cerr << "(the browser check was skipped: no Chromium or no three.js)\n";
  } else {
    EXPECT_EQ(WEXITSTATUS(status), 0) << check;
  }

  // A re-run reuses everything and reports the same tables.
  std::string out2, err2;
  ASSERT_EQ(Proca(args, &out2, &err2), 0) << err2;
  EXPECT_THAT(err2, ::testing::Not(HasSubstr("proca: error")));
  EXPECT_THAT(err2, ::testing::Not(::testing::ContainsRegex("demo \\[[0-9]+\\] [^\n]*: [0-9.]+ s\n")));
  std::ifstream in2(demo / "report" / "tables.json");
  EXPECT_EQ(json::parse(in2), tables);
  std::ifstream peer_in2(demo / "report" / "colmap-tables.json");
  EXPECT_EQ(json::parse(peer_in2), peer);

  // Other options would mix two runs in one folder: refused.
  std::vector<std::string> changed = args;
  changed[changed.size() - 3] = "2";  // --query-stride
  EXPECT_EQ(Proca(changed, &out, &err), 1);
  EXPECT_THAT(err, HasSubstr(demo.string() + ": holds a demo run with --query-stride 1 (now 2)"));
  // A folder from before --proca-input existed coded PROCA at index's
  // default, one from before --recolour-member had no second PROCA-all
  // run; neither is reused with today's defaults.
  for (const auto& [key, message] : std::vector<std::pair<std::string, std::string>>{
           {"proca_input", "--proca-input 0 (now 256)"}, {"recolour_member", "--recolour-member 0.0 (now 0.5)"}}) {
    const fs::path old_folder = dir / ("old-" + key);
    fs::create_directories(old_folder);
    {
      std::ifstream kept(demo / "demo-options.json");
      json o = json::parse(kept);
      o.erase(key);
      std::ofstream(old_folder / "demo-options.json") << o.dump(1);
    }
    std::vector<std::string> on_old = args;
    on_old[7] = old_folder.string();  // --out
    EXPECT_EQ(Proca(on_old, &out, &err), 1);
    EXPECT_THAT(err, HasSubstr(old_folder.string() + ": holds a demo run with " + message));
  }
  // A coding size proca index would refuse is refused before any stage.
  EXPECT_EQ(Proca({"demo", "--out", (dir / "other").string(), "--preset", "tiny", "--proca-input", "30"}, &out, &err),
            1);
  EXPECT_THAT(err, HasSubstr("--proca-input 30 is not a multiple of 4"));
  EXPECT_FALSE(fs::exists(dir / "other"));
  // A slice the preset lacks fails with one line (after the 3-second synth).
  EXPECT_EQ(Proca({"demo", "--out", (dir / "other").string(), "--preset", "tiny", "--colmap-slice", "7"}, &out, &err),
            1);
  EXPECT_THAT(err, HasSubstr("--colmap-slice 7: the tiny preset has no such slice"));
}

}  // namespace
}  // namespace proca
