#include "dataset/cmu_dataset.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "support/error_of.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr const char* kIntrinsics =
    "# CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
    "c0 OPENCV 1024 768 868.993378 866.063001 525.942323 420.042529 -0.399431 0.188924 "
    "0.000153 0.000571\n"
    "c1 OPENCV 1024 768 873.382641 876.489513 529.324138 397.272397 -0.397066 0.181925 "
    "0.000176 -0.000579\n";

// A two-slice dataset in the Extended CMU-Seasons layout.
void MakeDataset(const testing::TempDir& dir) {
  dir.Write("intrinsics.txt", kIntrinsics);
  dir.Write("slice2/ground-truth-database-images-slice2.txt",
            "img_00001_c0_1301925321000000us.jpg 1 0 0 0 1 2 3\n"
            "img_00001_c1_1301925321000000us.jpg 1 0 0 0 1.5 2 3\n");
  dir.Write("slice2/test-images-slice2.txt",
            "img_00100_c0_1283347879534213us.jpg\nimg_00100_c1_1283347879534213us.jpg\n");
  dir.Write("slice2/camera-poses/b.txt", "img_00100_c1_1283347879534213us.jpg 1 0 0 0 4 5 6\n");
  dir.Write("slice2/camera-poses/a.txt", "img_00100_c0_1283347879534213us.jpg 1 0 0 0 4 5 7\n");
  std::filesystem::create_directories(dir / "slice2/database");
  std::filesystem::create_directories(dir / "slice2/query");
  dir.Write("slice19/ground-truth-database-images-slice19.txt", "");
  dir.Write("slice19/test-images-slice19.txt", "");
  dir.Write("not-a-slice/readme.txt", "");
}

TEST(CmuDatasetTest, AreasFollowCmuSliceRanges) {
  EXPECT_EQ(AreaOfSlice(2), Area::kUrban);
  EXPECT_EQ(AreaOfSlice(8), Area::kUrban);
  EXPECT_EQ(AreaOfSlice(9), Area::kSuburban);
  EXPECT_EQ(AreaOfSlice(17), Area::kSuburban);
  EXPECT_EQ(AreaOfSlice(18), Area::kPark);
  EXPECT_EQ(AreaOfSlice(25), Area::kPark);
  EXPECT_THROW(AreaOfSlice(1), InputError);
  EXPECT_THROW(AreaOfSlice(26), InputError);
  EXPECT_EQ(AreaName(Area::kSuburban), "Suburban");
}

TEST(CmuDatasetTest, ParsesImageNames) {
  const CmuImageName n = ParseCmuImageName("slice3/query/img_00122_c1_1303398474779439us.jpg");
  EXPECT_EQ(n.index, 122);
  EXPECT_EQ(n.camera_id, "c1");
  EXPECT_EQ(n.timestamp_us, 1303398474779439);
  EXPECT_EQ(CameraIdOfImage("img_00001_c0_1301925321000000us.png"), "c0");
  const CmuImageName rect = ParseCmuImageName("query/img_01555_c1_1283347879534213us_rect.jpg");
  EXPECT_EQ(rect.index, 1555);
  EXPECT_EQ(rect.camera_id, "c1");
  EXPECT_EQ(rect.timestamp_us, 1283347879534213);
  for (const char* bad : {"image_00122_c1_1303398474779439us.jpg", "img_00122_c1.jpg",
                          "img_00122_x1_1303398474779439us.jpg", "img_00122_c1_13033984us",
                          "img_0a122_c1_1303398474779439us.jpg", "img_00122_c1_us.jpg",
                          "img_00122_c1_1303398474779439us_rect", "img_00122_c1_1303398474779439us.jpg_rect.jpg",
                          "img_00122_c1_1303398474779439us_left.jpg"}) {
    EXPECT_THROW(ParseCmuImageName(bad), InputError) << bad;
  }
}

TEST(CmuDatasetTest, OpensTheLayout) {
  testing::TempDir dir;
  MakeDataset(dir);
  const CmuDataset ds = CmuDataset::Open(dir.path());
  EXPECT_THAT(ds.SliceNumbers(), ElementsAre(2, 19));
  EXPECT_EQ(ds.Slice(19).area, Area::kPark);
  EXPECT_EQ(ds.Slice(2).DatabaseDir(), dir / "slice2/database");
  EXPECT_EQ(ds.Slice(2).ColmapDatabaseFile(), dir / "slice2/database2.db");
  EXPECT_EQ(ds.intrinsics().size(), 2u);
  EXPECT_EQ(ds.CameraOfImage("img_00001_c1_1301925321000000us.jpg").params()[0], 873.382641);

  const std::vector<NamedPose> db = ds.DatabasePoses(2);
  ASSERT_EQ(db.size(), 2u);
  EXPECT_DOUBLE_EQ(db[1].pose.Center().x(), 1.5);
  EXPECT_THAT(ds.TestImages(2), ElementsAre("img_00100_c0_1283347879534213us.jpg",
                                            "img_00100_c1_1283347879534213us.jpg"));
  ASSERT_TRUE(ds.HasQueryPoses(2));
  const std::vector<NamedPose> q = ds.QueryPoses(2);
  ASSERT_EQ(q.size(), 2u);
  EXPECT_EQ(q[0].name, "img_00100_c0_1283347879534213us.jpg");  // a.txt before b.txt
  EXPECT_FALSE(ds.HasQueryPoses(19));
  EXPECT_TRUE(ds.QueryPoses(19).empty());
}

TEST(CmuDatasetTest, MissingPiecesAreNamed) {
  testing::TempDir dir;
  EXPECT_THAT([&] { CmuDataset::Open(dir / "nope"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("dataset folder does not exist")));
  EXPECT_THAT([&] { CmuDataset::Open(dir.path()); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("intrinsics.txt: missing")));
  MakeDataset(dir);
  const CmuDataset ds = CmuDataset::Open(dir.path());
  EXPECT_THAT([&] { ds.Slice(5); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("no slice5 (slices present: 2 19)")));
  EXPECT_THAT([&] { ds.CameraOfImage("img_00001_c7_1301925321000000us.jpg"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("no camera 'c7'")));
}

TEST(CmuDatasetTest, SliceOutsideCmuRangeIsAnError) {
  testing::TempDir dir;
  MakeDataset(dir);
  dir.Write("slice30/test-images-slice30.txt", "");
  EXPECT_THAT([&] { CmuDataset::Open(dir.path()); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("slice 30 is outside")));
}

// A query's pose in two files (MakeDataset's b.txt has this one), and a
// pose file without poses (its queries would drop out of the benchmark).
TEST(CmuDatasetTest, BadQueryPoseFilesAreErrors) {
  const testing::FileCase cases[] = {
      {"c.txt", "img_00100_c1_1283347879534213us.jpg 1 0 0 0 4 5 6\n", "c.txt: image"},
      {"query-20110421.txt", "# no poses\n", "query-20110421.txt: holds no poses"},
  };
  for (const auto& c : cases) {
    testing::TempDir dir;
    MakeDataset(dir);
    dir.Write(std::string("slice2/camera-poses/") + c.file, c.content);
    const CmuDataset ds = CmuDataset::Open(dir.path());
    EXPECT_THAT([&] { ds.QueryPoses(2); }, ::testing::ThrowsMessage<InputError>(HasSubstr(c.message))) << c.file;
  }
}

// Editors on Windows start text files with a byte order mark; it is not part
// of the first name (nor does it turn a comment into a record).
TEST(CmuDatasetTest, AByteOrderMarkIsIgnored) {
  testing::TempDir dir;
  MakeDataset(dir);
  dir.Write("intrinsics.txt", std::string("\xEF\xBB\xBF") + kIntrinsics);
  dir.Write("slice2/camera-poses/a.txt", "\xEF\xBB\xBFimg_00100_c0_1283347879534213us.jpg 1 0 0 0 4 5 7\n");
  const CmuDataset ds = CmuDataset::Open(dir.path());
  EXPECT_EQ(ds.QueryPoses(2).front().name, "img_00100_c0_1283347879534213us.jpg");
}

TEST(CmuDatasetTest, DuplicateTestImageIsAnError) {
  testing::TempDir dir;
  MakeDataset(dir);
  dir.Write("slice19/test-images-slice19.txt", "a.jpg\n\na.jpg\n");
  const CmuDataset ds = CmuDataset::Open(dir.path());
  EXPECT_THAT([&] { ds.TestImages(19); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("test-images-slice19.txt:3:")));
}

}  // namespace
}  // namespace proca
