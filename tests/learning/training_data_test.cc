#include "learning/training_data.h"

#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "learning/training_fixture.h"
#include "support/error_of.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

using ::testing::HasSubstr;

using testing::ErrorOf;

TEST(TrainingDataTest, ReadsTheProcaLayoutWithOcclusionLabels) {
  testing::TempDir dir;
  testing::WriteProcaLayout(dir.path());
  const TrainingSet set = LoadTrainingSet(dir.path());
  EXPECT_TRUE(set.occlusion_labels);
  EXPECT_EQ(set.appearances, (std::vector<std::string>{"A", "B", "C"}));
  ASSERT_EQ(set.domains.size(), 6u);
  int occluded = 0;
  for (const ProcaDomain& d : set.domains) occluded += d.occluded;
  EXPECT_EQ(occluded, 3);
  EXPECT_EQ(set.ImageCount(), 18u);
}

TEST(TrainingDataTest, ReadsDomainFoldersAsAppearancesWithoutOcclusion) {
  testing::TempDir dir;
  testing::WriteDomainFolders(dir.path(), 5);
  const TrainingSet set = LoadTrainingSet(dir.path(), {1, 4});
  EXPECT_FALSE(set.occlusion_labels);
  EXPECT_EQ(set.appearances, (std::vector<std::string>{"summer", "winter"}));
  ASSERT_EQ(set.images.size(), 2u);
  ASSERT_EQ(set.images[0].size(), 3u);  // frames 1, 2, 3 only
  EXPECT_EQ(set.images[0][0].filename(), "frame1.png");
}

TEST(TrainingDataTest, AFrameRangeThatEmptiesADomainIsRefusedOrDroppedOnRequest) {
  testing::TempDir dir;
  testing::WriteProcaLayout(dir.path());
  std::ofstream(dir / "labels.json") << R"({"CMU_urban/trainA": ["img0.png", "img1.png", "img2.png"],
                                            "CMU_urban/trainAO": ["img0.png"],
                                            "CMU_urban/trainB": ["img0.png", "img1.png"]})";
  TrainingSetOptions held_out{1, -1};
  EXPECT_THAT(ErrorOf([&] { LoadTrainingSet(dir.path(), held_out); }),
              HasSubstr("domain \"CMU_urban/trainAO\" has no images"));
  held_out.drop_emptied_domains = true;
  const TrainingSet set = LoadTrainingSet(dir.path(), held_out);
  ASSERT_EQ(set.domains.size(), 2u);
  EXPECT_EQ(set.domains[0].folder, "CMU_urban/trainA");
  EXPECT_EQ(set.domains[1].folder, "CMU_urban/trainB");
  EXPECT_EQ(set.appearances, (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(set.ImageCount(), 3u);
}

TEST(TrainingDataTest, BadDataIsNamed) {
  testing::TempDir dir;
  EXPECT_THAT(ErrorOf([&] { LoadTrainingSet(dir / "absent"); }), HasSubstr("not found"));

  testing::WriteDomainFolders(dir / "empty");
  std::filesystem::create_directories(dir / "empty" / "autumn");
  EXPECT_THAT(ErrorOf([&] { LoadTrainingSet(dir / "empty"); }), HasSubstr("autumn: domain folder has no images"));

  testing::WriteProcaLayout(dir / "labelled");
  std::ofstream(dir / "labelled" / "labels.json") << R"({"CMU_urban/trainA": ["img0.png", "ghost.png"],
                                                        "CMU_urban/trainB": ["img0.png"]})";
  EXPECT_THAT(ErrorOf([&] { LoadTrainingSet(dir / "labelled"); }),
              HasSubstr("\"CMU_urban/trainA\" names ghost.png"));

  testing::WriteDomainFolders(dir / "broken");
  std::ofstream(dir / "broken" / "winter" / "frame9.png") << "not an image";
  const TrainingSet set = LoadTrainingSet(dir / "broken");
  EXPECT_THAT(ErrorOf([&] { ReadTrainingImages(set, 32); }), HasSubstr("frame9.png: cannot read image"));

  // The folder the label file names, given instead of the label file's own.
  testing::WriteProcaLayout(dir / "layout");
  EXPECT_THAT(ErrorOf([&] { LoadTrainingSet(dir / "layout" / "CMU_urban"); }),
              HasSubstr("this is one folder of the PROCA layout"));
  EXPECT_THAT(ErrorOf([&] { LoadTrainingSet(dir / "layout" / "CMU_urban"); }),
              HasSubstr((dir / "layout" / "labels.json").string()));

  testing::WriteDomainFolders(dir / "one");
  std::filesystem::remove_all(dir / "one" / "winter");
  EXPECT_THAT(ErrorOf([&] { LoadTrainingSet(dir / "one"); }), HasSubstr("at least two appearance domains"));
}

TEST(TrainingDataTest, SamplerBalancesDomainsAndPairsDifferentAppearances) {
  testing::TempDir dir;
  testing::WriteProcaLayout(dir.path());
  const TrainingSet set = LoadTrainingSet(dir.path());
  PairSampler sampler(set, ProcaProfileByName("cpu"), 7);
  std::vector<int> per_domain(set.domains.size(), 0);
  for (int i = 0; i < 3000; ++i) {
    const TrainingPair p = sampler.Next();
    EXPECT_NE(set.domains[p.x.domain].appearance, set.domains[p.y.domain].appearance);
    EXPECT_LE(p.x.crop_x, 72 - 64);
    ++per_domain[p.x.domain];
    ++per_domain[p.y.domain];
  }
  for (int n : per_domain) EXPECT_NEAR(n, 1000, 150);

  // The saved state replays the same draws.
  const std::string state = sampler.State();
  const TrainingPair a = sampler.Next();
  sampler.SetState(state);
  const TrainingPair b = sampler.Next();
  EXPECT_EQ(a.x.index, b.x.index);
  EXPECT_EQ(a.y.domain, b.y.domain);
  EXPECT_EQ(a.y.crop_y, b.y.crop_y);
}

}  // namespace
}  // namespace proca
