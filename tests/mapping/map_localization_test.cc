// The fine stage against a real COLMAP-built map: oracle candidates from
// the map store, query features from OpenCV, pose from OpenGV and Ceres.
#include <cmath>
#include <iostream>
#include <map>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "dataset/cmu_conditions.h"
#include "dataset/cmu_dataset.h"
#include "eval/accuracy_table.h"
#include "geometry/pose_error.h"
#include "localization/map_candidates.h"
#include "localization/query_localizer.h"
#include "tiny_map_fixture.h"

namespace proca {
namespace {

LocalizationResult Localize(const ReferenceMap& map, const std::filesystem::path& image, const Camera& camera,
                            const Pose& truth, std::vector<std::uint32_t>* candidates_out = nullptr) {
  const ImageFeatures f = ExtractSiftFeatures(image);
  const std::vector<std::uint32_t> candidates = OracleCandidates(map, truth, {});
  std::vector<CandidateFeatures> cf;
  for (std::uint32_t c : candidates) cf.push_back(CandidateFeaturesOf(map, c));
  if (candidates_out) *candidates_out = candidates;
  return LocalizeQuery(camera, f, cf, map.images[candidates.front()].pose);
}

// A reference image localized against its own map must land on its own
// pose: this pins the keypoint convention of OpenCV's features against
// COLMAP's (a 0.25 px offset would show up here as a bias).
TEST_F(TinyMapTest, ReferenceImagesLocalizeOntoTheirOwnPoses) {
  const ReferenceMap map = LoadReferenceMap(MapStorePath(MapDir()));
  const CmuDataset ds = CmuDataset::Open(Dataset());
  std::vector<double> pos, rot;
  for (std::size_t i = 0; i < map.images.size(); i += 6) {
    const MapImage& im = map.images[i];
    const LocalizationResult r =
        Localize(map, ds.Slice(3).DatabaseDir() / im.name, map.cameras[im.camera].camera, im.pose);
    ASSERT_EQ(r.status, LocalizationStatus::kRefined) << im.name << ": " << r.message;
    const PoseError e = ComputePoseError(r.pose, im.pose);
    pos.push_back(e.position_m);
    rot.push_back(e.rotation_deg);
  }
  std::sort(pos.begin(), pos.end());
  std::sort(rot.begin(), rot.end());
  std::cout << "reference images: median " << pos[pos.size() / 2] << " m, " << rot[rot.size() / 2] << " deg\n";
  EXPECT_LT(pos[pos.size() / 2], 0.02);
  EXPECT_LT(rot[rot.size() / 2], 0.08);  // 0.05 measured; 0.12 with OpenCV keypoints taken +0.5 px
}

TEST_F(TinyMapTest, OracleCandidatesLocalizeTheQueries) {
  const ReferenceMap map = LoadReferenceMap(MapStorePath(MapDir()));
  const CmuDataset ds = CmuDataset::Open(Dataset());
  std::vector<GroupedOutcome> outcomes;
  std::map<std::string, int> status;
  for (const NamedPose& q : ds.QueryPoses(3)) {
    std::vector<std::uint32_t> candidates;
    const LocalizationResult r =
        Localize(map, ds.Slice(3).QueryDir() / q.name, ds.CameraOfImage(q.name), q.pose, &candidates);
    ++status[std::string(LocalizationStatusName(r.status))];
    ASSERT_TRUE(r.pose.Quaternion().coeffs().allFinite() && r.pose.Translation().allFinite()) << q.name;
    EXPECT_EQ(candidates.size(), 10u);
    if (r.status == LocalizationStatus::kRefined) {
      EXPECT_GE(r.inliers, 12);
      EXPECT_FALSE(r.contributing.empty());
    }
    outcomes.push_back({ConditionOfImage(q.name)->WeatherColumn(), ComputePoseError(r.pose, q.pose)});
  }
  const std::vector<AccuracyRow> rows = AccuracyByGroup(outcomes);
  for (const AccuracyRow& row : rows) {
    std::cout << row.group << " (" << row.accuracy.num_queries << "): " << row.accuracy.ToString() << "\n";
  }
  for (const auto& [s, n] : status) std::cout << s << ": " << n << "\n";
  // Measured 98.3 / 98.3 / 100 % on this seed; other tiny seeds with
  // repetitive glass facades at 256x192 go as low as 58 % (README).
  const AccuracyRow& all = rows.back();
  EXPECT_GE(all.accuracy.Fraction(0), 0.9);
  EXPECT_GE(all.accuracy.Fraction(2), 0.95);
}

TEST_F(TinyMapTest, CandidateNotInTheMapIsNamed) {
  const ReferenceMap map = LoadReferenceMap(MapStorePath(MapDir()));
  EXPECT_THAT([&] { CandidateFeaturesOf(map, 9999); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("candidate image 9999 is not in the map")));
}

TEST_F(TinyMapTest, NoCandidatesFailWithoutAPose) {
  const ReferenceMap map = LoadReferenceMap(MapStorePath(MapDir()));
  const MapImage& im = map.images.front();
  const ImageFeatures f = ExtractSiftFeatures(CmuDataset::Open(Dataset()).Slice(3).DatabaseDir() / im.name);
  const LocalizationResult r = LocalizeQuery(map.cameras[im.camera].camera, f, {}, std::nullopt);
  EXPECT_EQ(r.status, LocalizationStatus::kFailed);
  EXPECT_THAT(r.message, ::testing::HasSubstr("fewer than 4"));
  const LocalizationResult fb = LocalizeQuery(map.cameras[im.camera].camera, f, {}, im.pose);
  EXPECT_EQ(fb.status, LocalizationStatus::kFallback);
}

}  // namespace
}  // namespace proca
