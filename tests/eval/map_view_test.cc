#include "eval/map_view.h"

#include <cmath>
#include <cstring>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/input_error.h"
#include "core/text_io.h"
#include "support/error_of.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using nlohmann::json;
using testing::ErrorOf;

// A level camera looking along +x at (x, 0, 0): world z is up, camera
// y (down) is world -z.
Pose LookingAlongX(double x) {
  Eigen::Matrix3d r;
  r << 0, -1, 0,  //
      0, 0, -1,   //
      1, 0, 0;
  return Pose(r, -r * Eigen::Vector3d(x, 0, 0));
}

ReferenceMap Route(int images, int points, std::uint8_t colour) {
  ReferenceMap m;
  m.cameras.push_back({"c0", Camera(CameraModel::kPinhole, 64, 48, {50, 50, 32, 24})});
  for (int i = 0; i < images; ++i) {
    MapImage im;
    im.name = "img_" + std::to_string(i) + ".jpg";
    im.pose = LookingAlongX(i);
    m.images.push_back(im);
  }
  for (int k = 0; k < points; ++k) {
    MapPoint p;
    p.xyz = Eigen::Vector3d(0.1 * k, 5 + 0.01 * k, 0.05 * k);
    p.rgb = {colour, colour, colour};
    m.points.push_back(p);
  }
  return m;
}

// The meta and the decoded bytes of a written view-data.js.
json ReadViewData(const fs::path& dir, std::string* bytes) {
  const std::string text = ReadWholeFile(dir / "view-data.js");
  const std::string prefix = "window.PROCA_VIEW = ";
  EXPECT_EQ(text.rfind(prefix, 0), 0u);
  const json j = json::parse(text.substr(prefix.size(), text.rfind(';') - prefix.size()));
  const std::string b64 = j["data"].get<std::string>();
  static const std::string digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  bytes->clear();
  std::uint32_t v = 0;
  int bits = 0;
  for (char c : b64) {
    if (c == '=') break;
    v = (v << 6) | static_cast<std::uint32_t>(digits.find(c));
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      bytes->push_back(static_cast<char>((v >> bits) & 0xff));
    }
  }
  return j["meta"];
}

class MapViewTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::is_regular_file(ThreeJsFolder() / "three.min.js")) GTEST_SKIP() << "three.js (libjs-three) not installed";
  }
};

TEST(MapViewClassTest, ClassesFollowTheBenchmarkThresholds) {
  ViewQuery q;
  q.truth = LookingAlongX(3);
  q.estimate = LookingAlongX(3.1);
  EXPECT_EQ(ClassifyViewQuery(q), ViewErrorClass::kFine);
  q.estimate = LookingAlongX(3.4);
  EXPECT_EQ(ClassifyViewQuery(q), ViewErrorClass::kMedium);
  q.estimate = LookingAlongX(7);
  EXPECT_EQ(ClassifyViewQuery(q), ViewErrorClass::kCoarse);
  q.estimate = LookingAlongX(30);
  EXPECT_EQ(ClassifyViewQuery(q), ViewErrorClass::kBeyond);
  q.status = "fallback";
  EXPECT_EQ(ClassifyViewQuery(q), ViewErrorClass::kFallback);
  q.status = "refined";
  q.truth.reset();
  EXPECT_EQ(ClassifyViewQuery(q), ViewErrorClass::kUnknown);
}

TEST_F(MapViewTest, WritesEveryLayerWithItsCounts) {
  testing::TempDir dir;
  const ReferenceMap a = Route(6, 40, 200), b = Route(4, 10, 100);
  ViewQueryGroup g{"PROCA + refine", "slice 1", {}};
  for (double x : {1.05, 2.4, 40.0}) {
    ViewQuery q;
    q.name = "q" + std::to_string(g.queries.size());
    q.estimate = LookingAlongX(x);
    q.truth = LookingAlongX(std::round(x > 10 ? 3 : x));
    q.inliers = 42;
    g.queries.push_back(q);
  }
  const MapViewCounts c = WriteMapView(dir / "view", {{"slice 1", &a}, {"slice 2", &b}}, {g});
  EXPECT_EQ(c.points, 50u);
  EXPECT_EQ(c.cameras, 10u);
  EXPECT_EQ(c.queries, 3u);
  for (const char* f : {"index.html", "view.js", "view-data.js", "three.min.js", "OrbitControls.js"}) {
    EXPECT_TRUE(fs::is_regular_file(dir / "view" / f)) << f;
  }
  EXPECT_FALSE(fs::exists(dir / "view.partial"));
  EXPECT_THAT(ReadWholeFile(dir / "view" / "index.html"), HasSubstr("<script src=\"view.js\">"));

  std::string bytes;
  const json meta = ReadViewData(dir / "view", &bytes);
  EXPECT_EQ(meta["colour"], "rgb");
  ASSERT_EQ(meta["maps"].size(), 2u);
  EXPECT_EQ(meta["maps"][1]["points"], json({40, 10}));
  EXPECT_EQ(meta["maps"][1]["cameras"], json({6, 4}));
  EXPECT_EQ(meta["groups"][0]["queries"], json({0, 3}));
  EXPECT_EQ(meta["queries"][0]["class"], 0);
  EXPECT_EQ(meta["queries"][1]["class"], 1);
  EXPECT_EQ(meta["queries"][2]["class"], 3);
  EXPECT_EQ(meta["queries"][2]["inliers"], 42);
  EXPECT_NEAR(meta["queries"][2]["position_error_m"].get<double>(), 37, 1e-9);
  // Every buffer lies inside the bytes, at an offset a Float32Array takes.
  for (const auto& [name, b] : meta["buffers"].items()) {
    EXPECT_EQ(b["offset"].get<std::size_t>() % 4, 0u) << name;
  }
  const json& cams = meta["buffers"]["cameras"];
  EXPECT_EQ(cams["count"], 14 * 10);
  ASSERT_LE(cams["offset"].get<std::size_t>() + 4 * cams["count"].get<std::size_t>(), bytes.size());
  // The view puts the cameras' up along +y and their mean centre at the
  // origin: the first camera (world x = 0; the mean of a's 0..5 and b's
  // 0..3 is 2.1) sits 2.1 from it, level with it.
  std::vector<float> c0(14);
  std::memcpy(c0.data(), bytes.data() + cams["offset"].get<std::size_t>(), sizeof(float) * 14);
  EXPECT_NEAR(std::hypot(c0[0], c0[2]), 2.1, 1e-5);
  EXPECT_NEAR(c0[1], 0.0, 1e-5);
  // Its y axis (image down) is the view's -y; the frustum's half angles.
  EXPECT_NEAR(c0[7], -1.0, 1e-5);
  EXPECT_NEAR(c0[12], 32.0 / 50, 1e-6);
  EXPECT_NEAR(c0[13], 24.0 / 50, 1e-6);
}

TEST_F(MapViewTest, SubsamplesToTheBudgetAndColoursByHeightWithoutColour) {
  testing::TempDir dir;
  const ReferenceMap a = Route(3, 1000, 0);
  MapViewOptions o;
  o.max_points = 100;
  const MapViewCounts c = WriteMapView(dir / "view", {{"m", &a}}, {}, o);
  EXPECT_LE(c.points, 100u);
  EXPECT_GT(c.points, 90u);  // the smallest voxel that fits: close to the budget
  std::string bytes;
  EXPECT_EQ(ReadViewData(dir / "view", &bytes)["colour"], "height");
}

TEST_F(MapViewTest, ReplacesAnEarlierViewAndRefusesAnythingElse) {
  testing::TempDir dir;
  const ReferenceMap a = Route(3, 5, 10), b = Route(5, 5, 10);
  WriteMapView(dir / "view", {{"m", &a}}, {});
  std::ofstream(dir / "view" / "stale.txt") << "x";
  EXPECT_EQ(WriteMapView(dir / "view", {{"m", &b}}, {}).cameras, 5u);
  EXPECT_FALSE(fs::exists(dir / "view" / "stale.txt"));

  fs::create_directories(dir / "other");
  std::ofstream(dir / "other" / "notes.txt") << "mine";
  EXPECT_THAT(ErrorOf([&] { WriteMapView(dir / "other", {{"m", &a}}, {}); }), HasSubstr("is not a proca view"));
  EXPECT_TRUE(fs::is_regular_file(dir / "other" / "notes.txt"));

  ReferenceMap empty;
  EXPECT_THAT(ErrorOf([&] { WriteMapView(dir / "v2", {{"empty", &empty}}, {}); }), HasSubstr("no reference image"));
  ViewQueryGroup g{"x", "m", {ViewQuery{}}};
  g.queries[0].name = "bad";
  g.queries[0].estimate = Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(NAN, 0, 0));
  EXPECT_THAT(ErrorOf([&] { WriteMapView(dir / "v3", {{"m", &a}}, {g}); }), HasSubstr("bad"));
  EXPECT_FALSE(fs::exists(dir / "v3"));
  EXPECT_FALSE(fs::exists(dir / "v3.partial"));
}

}  // namespace
}  // namespace proca
