#include "dataset/synth/synth.h"

#include <fstream>
#include <memory>
#include <set>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/input_error.h"
#include "dataset/camera_list_io.h"
#include "dataset/cmu_dataset.h"
#include "dataset/synth/image_files.h"
#include "geometry/geodetic.h"
#include "support/temp_dir.h"
#include "support/tiny_benchmark.h"

namespace proca {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every regular file under `root`, relative path -> contents.
std::map<std::string, std::string> Snapshot(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), root).string()] = ReadBytes(e.path());
  }
  return files;
}

// The tiny preset, rendered once for the whole suite.
class SynthTinyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    SynthOptions o;
    o.preset = "tiny";
    o.seed = 7;
    o.out = dir_->path() / "tiny";
    o.gps_noise_m = 2.0;
    summary_ = new SynthSummary(RenderSyntheticBenchmark(o));
  }
  static void TearDownTestSuite() {
    delete summary_;
    delete dir_;
  }
  static fs::path Out() { return dir_->path() / "tiny"; }
  static nlohmann::json Conditions() {
    std::ifstream in(Out() / "conditions.json");
    return nlohmann::json::parse(in);
  }

  static testing::TempDir* dir_;
  static SynthSummary* summary_;
};
testing::TempDir* SynthTinyTest::dir_ = nullptr;
SynthSummary* SynthTinyTest::summary_ = nullptr;

TEST_F(SynthTinyTest, WritesTheExtendedCmuSeasonsLayout) {
  EXPECT_EQ(summary_->slices, (std::vector<int>{3, 20}));
  const CmuDataset ds = CmuDataset::Open(Out());
  EXPECT_THAT(ds.SliceNumbers(), ::testing::ElementsAre(3, 20));
  EXPECT_EQ(ds.Slice(3).area, Area::kUrban);
  EXPECT_EQ(ds.Slice(20).area, Area::kPark);
  const Camera& c0 = ds.intrinsics().at("c0");
  EXPECT_EQ(c0.model(), CameraModel::kPinhole);
  EXPECT_EQ(c0.width(), 256);
  EXPECT_NEAR(c0.FocalX(), 868.99 / 4, 1e-9);  // CMU c0 scaled to 256x192
  std::size_t db = 0, queries = 0;
  for (int slice : ds.SliceNumbers()) {
    const std::vector<NamedPose> poses = ds.DatabasePoses(slice);
    EXPECT_EQ(poses.size(), 60u);  // 30 frames x 2 cameras
    for (const NamedPose& p : poses) {
      EXPECT_TRUE(fs::exists(ds.Slice(slice).DatabaseDir() / p.name)) << p.name;
      const CmuImageName n = ParseCmuImageName(p.name);
      EXPECT_EQ(ds.CameraOfImage(p.name).width(), 256);
      EXPECT_EQ(n.camera_id, p.name.substr(10, 2));
    }
    const std::vector<std::string> tests = ds.TestImages(slice);
    const std::vector<NamedPose> truth = ds.QueryPoses(slice);
    ASSERT_EQ(tests.size(), truth.size());
    std::set<std::string> with_truth;
    for (const NamedPose& p : truth) with_truth.insert(p.name);
    for (const std::string& t : tests) {
      EXPECT_TRUE(with_truth.count(t)) << t;
      EXPECT_TRUE(fs::exists(ds.Slice(slice).QueryDir() / t)) << t;
    }
    db += poses.size();
    queries += tests.size();
  }
  EXPECT_EQ(db, summary_->reference_images);
  EXPECT_EQ(queries, summary_->query_images);
  EXPECT_GT(queries, 0u);
  EXPECT_TRUE(fs::exists(Out() / "scene.ply"));
  EXPECT_TRUE(fs::exists(Out() / "contact-sheet.png"));
}

TEST_F(SynthTinyTest, TimestampsFollowEachConditionsDate) {
  const nlohmann::json c = Conditions();
  for (const auto& [name, info] : c["images"].items()) {
    const long long seconds = ParseCmuImageName(name).timestamp_us / 1000000;
    const std::time_t t = static_cast<std::time_t>(seconds);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char date[16];
    std::strftime(date, sizeof(date), "%Y-%m-%d", &tm);
    EXPECT_EQ(std::string(date), info["date"].get<std::string>()) << name;
  }
}

TEST_F(SynthTinyTest, QueryPosesNeverCoincideWithReferencePoses) {
  const CmuDataset ds = CmuDataset::Open(Out());
  for (int slice : ds.SliceNumbers()) {
    for (const NamedPose& q : ds.QueryPoses(slice)) {
      for (const NamedPose& r : ds.DatabasePoses(slice)) {
        EXPECT_GT((q.pose.Center() - r.pose.Center()).norm() +
                      (q.pose.Rotation() - r.pose.Rotation()).norm(),
                  1e-3);
      }
    }
  }
}

TEST_F(SynthTinyTest, OcclusionFractionEqualsTheMasksShare) {
  const nlohmann::json c = Conditions();
  std::size_t occluded = 0, clear = 0;
  for (const auto& [name, info] : c["images"].items()) {
    const fs::path rel(name);
    const fs::path mask = Out() / rel.begin()->string() / "masks" / (++rel.begin())->string() /
                          (rel.stem().string() + ".png");
    const double share = synth::ReadMaskShare(mask);
    EXPECT_NEAR(info["occlusion"].get<double>(), share, 1e-12) << name;
    EXPECT_EQ(info["occluded"].get<bool>(), share > 0.02) << name;
    (share > 0.02 ? occluded : clear)++;
  }
  // The benchmark is about occlusion: both kinds must occur.
  EXPECT_GT(occluded, 0u);
  EXPECT_GT(clear, 0u);
}

TEST_F(SynthTinyTest, TrainingSplitHasAll24FoldersAndTheLabelFile) {
  std::ifstream in(Out() / "training" / "CMU_Seasons_Occlusions.json");
  const nlohmann::json labels = nlohmann::json::parse(in);
  ASSERT_EQ(labels.size(), 24u);
  std::size_t total = 0;
  for (char d = 'A'; d <= 'L'; ++d) {
    for (const std::string suffix : {"", "O"}) {
      const std::string key = std::string("CMU_urban/train") + d + suffix;
      ASSERT_TRUE(labels.contains(key)) << key;
      EXPECT_FALSE(labels[key].empty()) << key;
      for (const auto& name : labels[key]) {
        const fs::path img = Out() / "training" / key / name.get<std::string>();
        EXPECT_TRUE(fs::exists(img)) << img;
        const double share =
            synth::ReadMaskShare(Out() / "training/CMU_urban/masks" / (img.stem().string() + ".png"));
        EXPECT_EQ(suffix == "O", share > 0.02) << img;
        ++total;
      }
    }
  }
  EXPECT_EQ(total, summary_->training_images);
}

TEST_F(SynthTinyTest, GpsIsTheCameraCentreThroughTheEnuFrame) {
  const CmuDataset ds = CmuDataset::Open(Out());
  std::map<std::string, Eigen::Vector3d> centres;
  for (int slice : ds.SliceNumbers()) {
    for (const NamedPose& p : ds.DatabasePoses(slice)) {
      centres["slice" + std::to_string(slice) + "/database/" + p.name] = p.pose.Center();
    }
  }
  const LocalEnuFrame enu({40.4406, -79.9959, 230.0});
  const auto read = [&](const char* file) {
    std::map<std::string, Eigen::Vector3d> out;
    std::ifstream in(Out() / file);
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream f(line);
      std::string name;
      GeodeticPoint g;
      f >> name >> g.latitude_deg >> g.longitude_deg >> g.altitude_m;
      out[name] = enu.ToEnu(g);
    }
    return out;
  };
  const auto exact = read("gps-noiseless.txt");
  const auto noisy = read("gps.txt");
  double sq = 0;
  std::size_t n = 0;
  for (const auto& [name, c] : centres) {
    ASSERT_TRUE(exact.count(name)) << name;
    EXPECT_LT((exact.at(name) - c).norm(), 1e-6) << name;
    sq += (noisy.at(name) - c).squaredNorm();
    ++n;
  }
  // Noise of sigma 2 m per axis: the RMS distance is about 2 sqrt(3).
  EXPECT_NEAR(std::sqrt(sq / n), 2.0 * std::sqrt(3.0), 1.0);
}

TEST_F(SynthTinyTest, SameSeedGivesTheSameBytesWhateverTheThreadCount) {
  testing::TempDir other;
  SynthOptions o = testing::TinyBenchmark(other / "again", 7);
  o.gps_noise_m = 2.0;
  o.threads = 1;
  RenderSyntheticBenchmark(o);
  const auto a = Snapshot(Out()), b = Snapshot(o.out);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(b.at(name) == bytes) << name << " differs";
  }
}

TEST_F(SynthTinyTest, InterruptedRunResumesToTheSameBytes) {
  testing::TempDir other;
  const fs::path copy = other / "copy";
  fs::copy(Out(), copy, fs::copy_options::recursive);
  // An interruption: the manifest says unfinished and some images are missing.
  {
    std::ifstream in(copy / "synth-manifest.json");
    nlohmann::json m = nlohmann::json::parse(in);
    m["complete"] = false;
    m.erase("summary");
    std::ofstream(copy / "synth-manifest.json") << m.dump(2) << "\n";
  }
  std::vector<fs::path> removed;
  for (const auto& e : fs::directory_iterator(copy / "slice20" / "query")) {
    if (removed.size() < 5) removed.push_back(e.path());
  }
  for (const fs::path& p : removed) fs::remove(p);
  fs::remove(copy / "conditions.json");
  SynthOptions o;
  o.preset = "tiny";
  o.seed = 7;
  o.out = copy;
  o.gps_noise_m = 2.0;
  const SynthSummary s = RenderSyntheticBenchmark(o);
  EXPECT_TRUE(s.resumed);
  EXPECT_TRUE(Snapshot(copy) == Snapshot(Out()));
}

// --slices renders one slice of the whole world: its files are the whole
// render's, byte for byte (names included), and the training set too.
TEST_F(SynthTinyTest, ASliceRenderedAloneEqualsItsPartOfTheWholeRender) {
  testing::TempDir other;
  SynthOptions o = testing::TinyBenchmark(other / "one", 7);
  o.gps_noise_m = 2.0;
  o.slices = {20};
  const SynthSummary s = RenderSyntheticBenchmark(o);
  EXPECT_EQ(s.slices, (std::vector<int>{20}));
  EXPECT_FALSE(fs::exists(o.out / "slice3"));
  for (const char* part : {"slice20", "training"}) {
    EXPECT_TRUE(Snapshot(o.out / part) == Snapshot(Out() / part)) << part;
  }
  o.slices = {7};
  o.out = other / "none";
  EXPECT_THAT([&] { RenderSyntheticBenchmark(o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("--slices 7: the tiny preset has slices 3 20")));
}

TEST(SynthOptionsTest, BadOptionsAreClearErrors) {
  testing::TempDir dir;
  SynthOptions o;
  o.out = dir / "x";
  o.preset = "huge";
  EXPECT_THAT([&] { RenderSyntheticBenchmark(o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("unknown preset 'huge' (known: tiny, small, full)")));
  o.preset = "tiny";
  o.out = "/proc/proca-cannot-write-here";
  EXPECT_THAT([&] { RenderSyntheticBenchmark(o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("cannot create folder")));
  o.out = dir.Write("occupied/readme.txt", "mine").parent_path();
  EXPECT_THAT([&] { RenderSyntheticBenchmark(o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("is not empty (use --force")));
  EXPECT_TRUE(fs::exists(o.out / "readme.txt"));  // nothing was touched
  o.force = true;  // --force replaces only a synth output, never other files
  EXPECT_THAT([&] { RenderSyntheticBenchmark(o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("holds 'readme.txt', which proca synth did not write")));
  EXPECT_TRUE(fs::exists(o.out / "readme.txt"));
  o.force = false;
  o.out = dir / "y";
  o.width = 100;
  EXPECT_THAT([&] { RenderSyntheticBenchmark(o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("both --width and --height")));
  o.width = 0;
  o.train_frames = 1;
  EXPECT_THAT([&] { RenderSyntheticBenchmark(o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("--train-frames must be at least 2")));
}

}  // namespace
}  // namespace proca
