#include "learning/place_labels.h"

#include <cmath>
#include <fstream>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "dataset/cmu_dataset.h"
#include "learning/training_fixture.h"
#include "support/error_of.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

using ::testing::HasSubstr;

using testing::ErrorOf;

PlaceLabel Posed(double x, double heading_deg) {
  PlaceLabel l;
  l.posed = true;
  l.centre[0] = x;
  l.axis[0] = std::cos(heading_deg * M_PI / 180);
  l.axis[1] = std::sin(heading_deg * M_PI / 180);
  return l;
}

// Two aligned domain folders of 60 frames, labelled by frame (+-frames).
TrainingSet AlignedFolders(const std::filesystem::path& dir, int frames) {
  testing::WriteDomainFolders(dir, 60);
  TrainingSet set = LoadTrainingSet(dir);
  PlaceLabelOptions o;
  o.aligned_frames = frames;
  LoadPlaceLabels(o, &set);
  return set;
}

// Every anchor p of a fully mined batch lies within p * `step` frames of
// the first: each was drawn near an anchor before it.
void ExpectAnchorsNearTheFirst(const TrainingSet& set, const PlaceBatch& b, int step) {
  const int first = set.places[b.samples[0].domain][b.samples[0].index].frame;
  for (std::size_t p = 1; 2 * p < b.samples.size(); ++p) {
    const TrainingSample& s = b.samples[2 * p];
    EXPECT_LE(std::abs(set.places[s.domain][s.index].frame - first), step * static_cast<int>(p));
  }
}

TEST(PlaceLabelsTest, RelationIsSamePlaceWithinTheRuleAnotherBeyondTwiceIt) {
  PlaceRule rule;
  rule.max_distance_m = 5, rule.max_angle_deg = 30;  // the recall positives; 2 frames
  EXPECT_EQ(PlaceRelation(Posed(0, 0), Posed(4.9, 20), rule), 1);
  EXPECT_EQ(PlaceRelation(Posed(0, 0), Posed(7, 0), rule), 0);    // neither
  EXPECT_EQ(PlaceRelation(Posed(0, 0), Posed(10.5, 0), rule), -1);
  EXPECT_EQ(PlaceRelation(Posed(0, 0), Posed(0, 45), rule), 0);
  EXPECT_EQ(PlaceRelation(Posed(0, 0), Posed(0, 90), rule), -1);  // the other camera of the rig
  PlaceLabel a, b;
  a.frame = 10;
  b.frame = 12;
  EXPECT_EQ(PlaceRelation(a, b, rule), 1);
  b.frame = 14;
  EXPECT_EQ(PlaceRelation(a, b, rule), 0);
  b.frame = 15;
  EXPECT_EQ(PlaceRelation(a, b, rule), -1);
  EXPECT_EQ(PlaceRelation(a, PlaceLabel{}, rule), 0);  // unlabelled
}

TEST(PlaceLabelsTest, GradedTargetsFallWithDistanceAndAngleAndAreZeroForNegatives) {
  PlaceRule rule;  // 1 m, 10 deg, 2 frames
  EXPECT_EQ(PlaceTarget(Posed(0, 0), Posed(0.2, 0), rule), 0);  // not graded
  rule.grading = 0.5;
  EXPECT_DOUBLE_EQ(PlaceTarget(Posed(0, 0), Posed(0, 0), rule), 1);
  EXPECT_NEAR(PlaceTarget(Posed(0, 0), Posed(0.5, 0), rule), std::exp(-0.5), 1e-12);  // u = 0.5 = g
  EXPECT_GT(PlaceTarget(Posed(0, 0), Posed(0.2, 0), rule), PlaceTarget(Posed(0, 0), Posed(0.9, 0), rule));
  EXPECT_GT(PlaceTarget(Posed(0, 0), Posed(0.2, 0), rule), PlaceTarget(Posed(0, 0), Posed(0.2, 8), rule));
  EXPECT_GT(PlaceTarget(Posed(0, 0), Posed(1.5, 0), rule), 0);  // in between: counted, weakly
  EXPECT_EQ(PlaceTarget(Posed(0, 0), Posed(2.5, 0), rule), 0);  // a negative
  EXPECT_EQ(PlaceTarget(Posed(0, 0), Posed(0, 25), rule), 0);
  PlaceLabel a, b;
  a.frame = 10;
  b.frame = 11;
  EXPECT_NEAR(PlaceTarget(a, b, rule), std::exp(-0.5), 1e-12);  // 1 frame of 2 = 0.5 rules
  b.frame = 15;
  EXPECT_EQ(PlaceTarget(a, b, rule), 0);
  EXPECT_EQ(PlaceTarget(a, PlaceLabel{}, rule), 0);
}

TEST(PlaceLabelsTest, HardNegativesAreNearbyNegativesViewingTheSameWay) {
  PlaceRule rule;
  rule.max_distance_m = 5, rule.max_angle_deg = 30;  // negatives beyond 10 m
  EXPECT_TRUE(IsHardNegative(Posed(0, 0), Posed(12, 10), rule, 4));
  EXPECT_FALSE(IsHardNegative(Posed(0, 0), Posed(4, 0), rule, 4));    // the same place
  EXPECT_FALSE(IsHardNegative(Posed(0, 0), Posed(8, 0), rule, 4));    // neither
  EXPECT_FALSE(IsHardNegative(Posed(0, 0), Posed(25, 0), rule, 4));   // too far to be confused
  EXPECT_FALSE(IsHardNegative(Posed(0, 0), Posed(12, 90), rule, 4));  // looks the other way
  PlaceLabel a, b;
  a.frame = 10;
  b.frame = 17;
  EXPECT_TRUE(IsHardNegative(a, b, rule, 4));  // 2 frames x 4
  b.frame = 19;
  EXPECT_FALSE(IsHardNegative(a, b, rule, 4));
}

TEST(PlaceLabelsTest, MiningDrawsAnchorsNearTheFirstAndWithoutItTheStreamIsUnchanged) {
  testing::TempDir dir;
  const TrainingSet set = AlignedFolders(dir.path(), 1);
  PlaceRule rule;
  rule.frames = 1;  // negatives beyond 2 frames; hard ones within 4
  PlaceMining all;
  all.share = 1;
  PlaceSampler mined(set, 72, 64, rule, 3, all);
  for (int round = 0; round < 5; ++round) ExpectAnchorsNearTheFirst(set, mined.Next(4), 4);
  // A share of 0 draws exactly what a sampler without mining draws.
  PlaceSampler plain(set, 72, 64, rule, 3), off(set, 72, 64, rule, 3, PlaceMining{});
  for (int round = 0; round < 3; ++round) EXPECT_EQ(plain.Next(4).relation, off.Next(4).relation);
}

TEST(PlaceLabelsTest, RecolouringMarksItsShareOfImagesAndWithoutItTheStreamIsUnchanged) {
  testing::TempDir dir;
  const TrainingSet set = AlignedFolders(dir.path(), 1);
  PlaceRule rule;
  rule.frames = 1;
  PlaceRecolour every, half;
  every.share = 1, half.share = 0.5;
  PlaceSampler all(set, 72, 64, rule, 3, {}, every), some(set, 72, 64, rule, 3, {}, half);
  int on = 0, drawn = 0;
  for (int round = 0; round < 20; ++round) {
    for (const TrainingSample& s : all.Next(4).samples) {
      EXPECT_TRUE(s.recolour.on);
      EXPECT_GE(s.recolour.width, 0.1f);
      EXPECT_LE(s.recolour.width, 0.4f);
      for (float c : s.recolour.colour) EXPECT_LE(std::abs(c), 1.f);
    }
    for (const TrainingSample& s : some.Next(4).samples) on += s.recolour.on ? 1 : 0, ++drawn;
  }
  EXPECT_GT(on, drawn / 4);
  EXPECT_LT(on, 3 * drawn / 4);
  // A share of 0 draws exactly what a sampler without recolouring draws.
  PlaceSampler plain(set, 72, 64, rule, 3), off(set, 72, 64, rule, 3, {}, PlaceRecolour{});
  for (int round = 0; round < 3; ++round) {
    const PlaceBatch a = plain.Next(4), b = off.Next(4);
    EXPECT_EQ(a.relation, b.relation);
    for (std::size_t i = 0; i < a.samples.size(); ++i) {
      EXPECT_EQ(a.samples[i].crop_x, b.samples[i].crop_x);
      EXPECT_FALSE(b.samples[i].recolour.on);
    }
  }
}

TEST(PlaceLabelsTest, AGradedRuleMinesNearPlacesAndGivesEveryPairItsTarget) {
  testing::TempDir dir;
  const TrainingSet set = AlignedFolders(dir.path(), 2);
  PlaceRule rule;
  rule.frames = 2;
  rule.grading = 0.5;
  PlaceMining near;
  near.share = 1;
  near.scale = 1;  // within the rule itself: positives, which binary mining never draws
  PlaceSampler sampler(set, 72, 64, rule, 5, near);
  for (int round = 0; round < 5; ++round) {
    const PlaceBatch b = sampler.Next(4);
    const std::size_t n = b.samples.size();
    ASSERT_EQ(b.target.size(), n * n);
    ExpectAnchorsNearTheFirst(set, b, 2);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < n; ++j) {
        const TrainingSample& x = b.samples[i];
        const TrainingSample& y = b.samples[j];
        const double t = i == j ? 0 : PlaceTarget(set.places[x.domain][x.index], set.places[y.domain][y.index], rule);
        EXPECT_FLOAT_EQ(b.target[i * n + j], static_cast<float>(t));
        if (b.relation[i * n + j] == 1) {
          EXPECT_GT(b.target[i * n + j], 0);
        }
        if (b.relation[i * n + j] == -1) {
          EXPECT_EQ(b.target[i * n + j], 0);
        }
      }
    }
  }
  rule.grading = 0;
  EXPECT_TRUE(PlaceSampler(set, 72, 64, rule, 5).Next(4).target.empty());
}

TEST(PlaceLabelsTest, AlignedFramesLabelByPositionAndTheSamplerPairsAcrossDomains) {
  testing::TempDir dir;
  testing::WriteDomainFolders(dir.path(), 12);
  TrainingSet set = LoadTrainingSet(dir.path(), {2, 10});
  PlaceLabelOptions o;
  o.aligned_frames = 0;
  LoadPlaceLabels(o, &set);
  EXPECT_EQ(set.place_source, "aligned frames");
  ASSERT_EQ(set.places.size(), 2u);
  EXPECT_EQ(set.places[1][0].frame, 2);  // positions count from the folder's start, not the cut
  EXPECT_EQ(set.places[1][7].frame, 9);
  PlaceRule rule;
  rule.frames = 0;
  PlaceSampler sampler(set, 72, 64, rule, 7);
  EXPECT_EQ(sampler.Anchors(), 16u);
  const PlaceBatch b = sampler.Next(6);
  ASSERT_EQ(b.samples.size(), 12u);
  for (std::size_t p = 0; p < 6; ++p) {
    const TrainingSample& x = b.samples[2 * p];
    const TrainingSample& y = b.samples[2 * p + 1];
    EXPECT_NE(x.domain, y.domain);
    EXPECT_EQ(set.places[x.domain][x.index].frame, set.places[y.domain][y.index].frame);
    EXPECT_EQ(b.relation[2 * p * 12 + 2 * p + 1], 1);
    EXPECT_FALSE(x.flip || y.flip);
  }
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_EQ(b.relation[i * 12 + i], 0);
    for (std::size_t j = 0; j < 12; ++j) EXPECT_EQ(b.relation[i * 12 + j], b.relation[j * 12 + i]);
  }
  // The state round-trips: the same batches follow.
  const std::string state = sampler.State();
  const PlaceBatch next = sampler.Next(3);
  sampler.SetState(state);
  EXPECT_EQ(sampler.Next(3).relation, next.relation);
}

TEST(PlaceLabelsTest, PosesBesideTheLabelFileAreFoundAndEveryImageMustHaveOne) {
  testing::TempDir dir;
  testing::WriteProcaLayout(dir.path(), 3);
  // The fixture names image i the same in every folder: one pose per name.
  std::ofstream(dir / kTrainingPosesFile) << "img0.png 1 0 0 0 0 0 0\nimg1.png 1 0 0 0 20 0 0\n";
  TrainingSet set = LoadTrainingSet(dir.path());
  EXPECT_THAT(ErrorOf([&] { LoadPlaceLabels({}, &set); }), HasSubstr("has no pose for the training image"));
  std::ofstream(dir / kTrainingPosesFile, std::ios::app) << "img2.png 1 0 0 0 40 0 0\n";
  LoadPlaceLabels({}, &set);
  EXPECT_THAT(set.place_source, HasSubstr(kTrainingPosesFile));
  PlaceSampler sampler(set, 72, 64, PlaceRule{}, 1);
  EXPECT_EQ(sampler.Anchors(), 18u);  // each image has its place in five other folders
  PlaceLabelOptions off;
  off.enabled = false;
  LoadPlaceLabels(off, &set);
  EXPECT_TRUE(set.places.empty());
  PlaceLabelOptions aligned;
  aligned.aligned_frames = 1;
  EXPECT_THAT(ErrorOf([&] { LoadPlaceLabels(aligned, &set); }), HasSubstr("give poses instead"));
  aligned.poses = dir / kTrainingPosesFile;
  EXPECT_THAT(ErrorOf([&] { LoadPlaceLabels(aligned, &set); }), HasSubstr("give one"));
}

}  // namespace
}  // namespace proca
