#include "retrieval/retrieval_index.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "dataset/synth/image_files.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A map of `n` images (no points: retrieval needs none) whose files are
// random-noise thumbnails in `dir`.
ReferenceMap MakeMap(const fs::path& dir, int n) {
  ReferenceMap map;
  map.cameras.push_back({"c0", Camera(CameraModel::kPinhole, 64, 48, {50, 50, 32, 24})});
  map.cameras.push_back({"c1", Camera(CameraModel::kPinhole, 64, 48, {50, 50, 32, 24})});
  std::mt19937 rng(9);
  std::uniform_int_distribution<int> u(0, 255);
  for (int i = 0; i < n; ++i) {
    MapImage im;
    im.name = "img_" + std::to_string(i) + ".png";
    im.camera = static_cast<std::uint32_t>(i % 2);
    im.pose = Pose::FromCenter(Eigen::Quaterniond::Identity(), Eigen::Vector3d(i, 0, 0));
    map.images.push_back(im);
    std::vector<std::uint8_t> rgb(64 * 48 * 3);
    for (std::uint8_t& c : rgb) c = static_cast<std::uint8_t>(u(rng));
    synth::WriteRgbImage(dir / im.name, 64, 48, rgb);
  }
  return map;
}

TEST(RetrievalIndexTest, SavedIndexSearchesLikeTheBuiltOneAndEveryImageFindsItself) {
  testing::TempDir dir;
  const ReferenceMap map = MakeMap(dir.path(), 12);
  DescriptorOptions o;
  o.method = "tiny";
  o.tiny.width = 32;
  o.tiny.height = 24;
  // ivfpq needs 256 images to train; PlaceIndexTypeTest covers it.
  for (const char* type : {"flat", "flat16", "hnsw"}) {
  SCOPED_TRACE(type);
  PlaceIndexOptions search;
  search.type = IndexTypeNamed(type);
  const RetrievalIndex built = RetrievalIndex::Build(map, dir.path(), o, {}, search);
  built.Save(dir / "index");
  EXPECT_FALSE(fs::exists(dir / "index.partial"));
  EXPECT_EQ(fs::exists(dir / "index" / "index.faiss"), std::string(type) != "flat");
  const RetrievalIndex loaded = RetrievalIndex::Load(dir / "index");
  loaded.CheckBuiltFor(map, "index");
  EXPECT_EQ(NameOf(loaded.search_options().type), type);
  EXPECT_EQ(loaded.size(), 12u);
  EXPECT_EQ(loaded.BytesPerImage(), 32u * 24u * 4u);
  for (const MapImage& im : map.images) {
    const std::vector<float> q = loaded.descriptor().Encode(dir / im.name);
    const std::vector<RetrievalHit> a = built.Search(q, 5), b = loaded.Search(q, 5);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].name, b[i].name);
      EXPECT_EQ(a[i].score, b[i].score);
    }
    EXPECT_EQ(a.front().name, im.name);
    // Same-camera search stays within the camera.
    for (const RetrievalHit& h : loaded.Search(q, 5, "c1")) {
      EXPECT_EQ(std::stoi(h.name.substr(4)) % 2, 1) << h.name;
    }
  }
  }
}

TEST(RetrievalIndexTest, BadInputIsRefused) {
  testing::TempDir dir;
  ReferenceMap map = MakeMap(dir.path(), 4);
  DescriptorOptions o;
  o.method = "tiny";
  RetrievalIndex::Build(map, dir.path(), o).Save(dir / "index");
  // Another map.
  ReferenceMap other = map;
  other.images.pop_back();
  EXPECT_THAT([&] { RetrievalIndex::Load(dir / "index").CheckBuiltFor(other, "index X"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("index X was built for another map")));
  // A query descriptor of the wrong size.
  EXPECT_THAT([&] { RetrievalIndex::Load(dir / "index").Search(std::vector<float>(7, 0.f), 1); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("query descriptor has 7 values")));
  // Truncated descriptors.
  fs::resize_file(dir / "index/descriptors.f32", 100);
  EXPECT_THAT([&] { RetrievalIndex::Load(dir / "index"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("descriptors.f32: truncated")));
  EXPECT_THAT([&] { RetrievalIndex::Load(dir / "nothing"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("not a proca index")));
  // An empty map, an unreadable reference image.
  EXPECT_THAT([&] { RetrievalIndex::Build(ReferenceMap{}, dir.path(), o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("no reference images")));
  dir.Write(map.images[2].name, "broken");
  EXPECT_THAT([&] { RetrievalIndex::Build(map, dir.path(), o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr(map.images[2].name + ": cannot read the image")));
}

// An index folder that cannot be moved aside (immutable, `chattr +i`):
// the save fails naming it, the old index stays whole, and no OUT.partial
// or OUT.old is left.
TEST(RetrievalIndexTest, AnIndexThatCannotBeReplacedStaysAndNothingIsLeftBeside) {
  testing::TempDir dir;
  const ReferenceMap map = MakeMap(dir.path(), 4);
  DescriptorOptions o;
  o.method = "tiny";
  const RetrievalIndex built = RetrievalIndex::Build(map, dir.path(), o);
  built.Save(dir / "index");
  const std::string chattr = "chattr +i " + (dir / "index").string() + " 2> /dev/null";
  if (std::system(chattr.c_str()) != 0) GTEST_SKIP() << "chattr +i is not permitted here";
  std::string error = "no error";
  try {
    built.Save(dir / "index");
  } catch (const InputError& e) {
    error = e.what();
  }
  EXPECT_EQ(std::system(("chattr -i " + (dir / "index").string()).c_str()), 0);
  EXPECT_THAT(error, HasSubstr((dir / "index").string() + ": cannot be replaced"));
  EXPECT_FALSE(fs::exists(dir / "index.partial"));
  EXPECT_FALSE(fs::exists(dir / "index.old"));
  EXPECT_NO_THROW(RetrievalIndex::Load(dir / "index").CheckBuiltFor(map, "index"));
}

// A hand-edited or foreign manifest is refused with its file named, never
// an internal error.
TEST(RetrievalIndexTest, AnEditedManifestIsRefused) {
  testing::TempDir dir;
  const ReferenceMap map = MakeMap(dir.path(), 4);
  DescriptorOptions o;
  o.method = "tiny";
  RetrievalIndex::Build(map, dir.path(), o).Save(dir / "index");
  std::string manifest;
  {
    std::ifstream in(dir / "index/manifest.json");
    manifest.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const auto edited = [&](const std::string& from, const std::string& to) {
    std::string m = manifest;
    const std::size_t at = m.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) m.replace(at, from.size(), to);
    dir.Write("index/manifest.json", m);
  };
  const auto error = [&] {
    try {
      RetrievalIndex::Load(dir / "index").CheckBuiltFor(map, "index X");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  edited("\"version\": 1", "\"version\": 2");
  EXPECT_THAT(error(), HasSubstr("manifest.json: index format version 2"));
  edited("\"method\": \"tiny\"", "\"method\": \"sift\"");
  EXPECT_THAT(error(), HasSubstr("names method \"sift\""));
  edited("\"dimension\": 3072", "\"dimension\": -1");
  EXPECT_THAT(error(), HasSubstr("dimension -1 disagrees"));
  edited("\"name\": \"img_2.png\"", "\"name\": \"img_9.png\"");
  EXPECT_THAT(error(), HasSubstr("index X lists the image img_9.png, which is not in the map"));
  dir.Write("index/manifest.json", "[1, 2]");
  EXPECT_THAT(error(), HasSubstr("manifest.json: not a proca index manifest"));
}

}  // namespace
}  // namespace proca
