// The library's localizer (proca/proca.h) on the tiny benchmark's slice-3
// map: compiled into the mapping suite's executable, whose fixture builds
// that map once with the real COLMAP (tests/mapping/tiny_map_fixture.h).
#include "proca/proca.h"

#include <algorithm>
#include <iostream>
#include <memory>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tiny_map_fixture.h"

namespace proca {
namespace {

using ::testing::HasSubstr;

LocalizerConfig OracleConfig() {
  LocalizerConfig c;
  c.retrieval = CandidateRetrieval::kOracle;
  return c;
}

// Every n-th query of the slice with ground truth.
std::vector<Query> SomeQueries(const std::filesystem::path& dataset, std::size_t n) {
  std::vector<Query> out;
  const std::vector<Query> all = QueriesFromCmuSlice(dataset, 3);
  for (std::size_t i = 0; i < all.size(); i += n) {
    if (all[i].truth) out.push_back(all[i]);
  }
  return out;
}

TEST_F(TinyMapTest, TheLibraryLocalizesQueriesOntoTheirTruth) {
  const ReferenceMap map = ReferenceMap::Load(MapDir());
  const Localizer localizer(map, nullptr, OracleConfig());
  const std::vector<Query> queries = SomeQueries(Dataset(), 4);
  ASSERT_GE(queries.size(), 10u);
  std::size_t fine = 0;
  for (const Query& q : queries) {
    const QueryResult r = localizer.Localize(q);
    EXPECT_EQ(r.name, q.name);
    EXPECT_EQ(r.candidates.size(), 10u);
    ASSERT_TRUE(r.pose.has_value()) << q.name << ": " << r.message;
    if (r.status != QueryStatus::kRefined) continue;
    ASSERT_TRUE(r.fine && r.covariance) << q.name;
    EXPECT_GE(r.fine->inliers, 12);
    EXPECT_TRUE(r.seconds.features && r.seconds.matching);
    const PoseError e = ComputePoseError(*r.pose, *q.truth);
    fine += e.position_m < 0.25 && e.rotation_deg < 2;
  }
  // The fine stage's own test (map_localization_test.cc) measured 98 % on
  // this map; the library must not lose what the stage finds.
  EXPECT_GE(fine, queries.size() * 9 / 10);
}

TEST_F(TinyMapTest, CopyModeReturnsTheFirstCandidatesPose) {
  const ReferenceMap map = ReferenceMap::Load(MapStorePath(MapDir()));
  LocalizerConfig config = OracleConfig();
  config.mode = PoseMode::kCopy;
  const Localizer localizer(map, nullptr, config);
  const Query q = SomeQueries(Dataset(), 7).front();
  const QueryResult r = localizer.Localize(q);
  ASSERT_EQ(r.status, QueryStatus::kCopied);
  EXPECT_FALSE(r.fine.has_value());
  const Pose& first = map.images[r.candidates.front().image].pose;
  EXPECT_EQ(r.pose->Translation(), first.Translation());
}

TEST_F(TinyMapTest, TwoThreadsLocalizeAsOneDoes) {
  const ReferenceMap map = ReferenceMap::Load(MapDir());
  const Localizer localizer(map, nullptr, OracleConfig());
  const std::vector<Query> queries = SomeQueries(Dataset(), 9);
  std::vector<QueryResult> alone, together(queries.size());
  for (const Query& q : queries) alone.push_back(localizer.Localize(q));
  std::thread other([&] {
    for (std::size_t i = 1; i < queries.size(); i += 2) together[i] = localizer.Localize(queries[i]);
  });
  for (std::size_t i = 0; i < queries.size(); i += 2) together[i] = localizer.Localize(queries[i]);
  other.join();
  for (std::size_t i = 0; i < queries.size(); ++i) {
    EXPECT_EQ(alone[i].status, together[i].status) << queries[i].name;
    ASSERT_EQ(alone[i].pose.has_value(), together[i].pose.has_value());
    if (alone[i].pose) {
      EXPECT_EQ(alone[i].pose->Matrix(), together[i].pose->Matrix()) << queries[i].name;
    }
  }
}

// A query handed over as pixels (a camera's frame) localizes as its file
// does, but for SIFT seeing the RGB's grey where the file's is the JPEG's Y
// channel (up to a grey level apart): the same status, poses a little apart.
TEST_F(TinyMapTest, AQueryInMemoryLocalizesAsItsFileDoes) {
  const ReferenceMap map = ReferenceMap::Load(MapDir());
  const Localizer localizer(map, nullptr, OracleConfig());
  double worst_m = 0, worst_deg = 0;
  for (Query q : SomeQueries(Dataset(), 6)) {
    const QueryResult from_file = localizer.Localize(q);
    q.pixels = std::make_shared<const ColorImage>(ReadColorImage(q.image));
    q.image.clear();
    const QueryResult from_pixels = localizer.Localize(q);
    ASSERT_EQ(from_file.status, from_pixels.status) << q.name << ": " << from_pixels.message;
    if (from_file.status != QueryStatus::kRefined) continue;
    const PoseError e = ComputePoseError(*from_pixels.pose, *from_file.pose);
    worst_m = std::max(worst_m, e.position_m);
    worst_deg = std::max(worst_deg, e.rotation_deg);
  }
  EXPECT_LT(worst_m, 0.01);  // measured 1e-5 m, 7e-5 deg (tiny preset)
  EXPECT_LT(worst_deg, 0.1);
  std::cout << "pixels against files: at most " << worst_m << " m, " << worst_deg << " deg apart\n";

  // Pixels that are not the camera's shape fail the query, naming it.
  Query q = SomeQueries(Dataset(), 6).front();
  auto odd = std::make_shared<ColorImage>();
  odd->width = 40;
  odd->height = 10;
  odd->rgb.assign(40 * 10 * 3, 128);
  q.pixels = odd;
  const QueryResult r = localizer.Localize(q);
  EXPECT_EQ(r.status, QueryStatus::kFailed);
  EXPECT_THAT(r.message, HasSubstr("query " + q.name + ": image is 40x10"));
}

TEST_F(TinyMapTest, ASequenceNarrowsTheCandidatesToTheMotion) {
  const ReferenceMap map = ReferenceMap::Load(MapDir());
  std::vector<Query> queries = QueriesFromCmuSlice(Dataset(), 3);
  std::vector<Query> c0;
  for (const Query& q : queries) {
    if (q.camera_key == "c0") c0.push_back(q);
  }
  std::sort(c0.begin(), c0.end(), [](const Query& a, const Query& b) { return a.time_s < b.time_s; });
  ASSERT_GE(c0.size(), 3u);
  ASSERT_GT(c0[1].time_s, c0[0].time_s);
  SequenceLocalizer sequence(map, nullptr, OracleConfig());
  const QueryResult first = sequence.Localize(c0[0]);
  ASSERT_EQ(first.status, QueryStatus::kRefined) << first.message;
  EXPECT_FALSE(first.prior.has_value());  // nothing before it
  const QueryResult second = sequence.Localize(c0[1]);
  ASSERT_TRUE(second.prior.has_value());
  EXPECT_EQ(second.prior->last_fix, c0[0].name);
  ASSERT_TRUE(second.candidates_from.has_value());
  EXPECT_EQ(*second.candidates_from, CandidatesFrom::kPrior);
  // The prior's candidates lie inside its circle.
  for (const Candidate& c : second.candidates) {
    EXPECT_LE((map.images[c.image].pose.Center() - second.prior->centre).norm(), second.prior->radius_m + 1e-9);
  }
}

TEST_F(TinyMapTest, BadInputIsAnInputErrorOrAFailedQuery) {
  const ReferenceMap map = ReferenceMap::Load(MapDir());
  EXPECT_THAT([&] { Localizer(map, nullptr, LocalizerConfig{}); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("need a Retriever")));
  EXPECT_THAT([&] { Retriever::Load(MapDir() / "no-such-index"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("no-such-index")));
  EXPECT_THAT([&] { ReferenceMap::Load(MapDir() / "missing.proca"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("missing.proca")));

  const Localizer localizer(map, nullptr, OracleConfig());
  Query q = SomeQueries(Dataset(), 5).front();
  q.image = MapDir() / "no-such-image.jpg";
  const QueryResult r = localizer.Localize(q);  // a query that cannot be read fails alone
  EXPECT_EQ(r.status, QueryStatus::kFailed);
  EXPECT_FALSE(r.pose.has_value());
  EXPECT_THAT(r.message, HasSubstr("no-such-image.jpg"));
  q.truth.reset();
  EXPECT_THAT([&] { localizer.Localize(q); }, ::testing::ThrowsMessage<InputError>(HasSubstr("ground truth")));
}

TEST(LocalizerConfigTest, NamesRoundTripAndNonsenseIsRefused) {
  for (const std::string& n : CandidateRetrievalNames()) EXPECT_EQ(NameOf(CandidateRetrievalNamed(n)), n);
  for (const std::string& n : PoseModeNames()) EXPECT_EQ(NameOf(PoseModeNamed(n)), n);
  EXPECT_THAT([] { CandidateRetrievalNamed("netvlad"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("index, oracle, exhaustive")));
  for (const QueryStatus s : {QueryStatus::kRefined, QueryStatus::kCopied, QueryStatus::kFallback,
                              QueryStatus::kFailed, QueryStatus::kPredicted, QueryStatus::kRig}) {
    EXPECT_EQ(QueryStatusNamed(std::string(NameOf(s))), s);
  }
  EXPECT_FALSE(QueryStatusNamed("lost").has_value());

  LocalizerConfig copy_all;
  copy_all.retrieval = CandidateRetrieval::kExhaustive;
  copy_all.mode = PoseMode::kCopy;
  EXPECT_THAT([&] { CheckLocalizerConfig(copy_all); }, ::testing::ThrowsMessage<InputError>(HasSubstr("ranked")));
  LocalizerConfig rerank_oracle;
  rerank_oracle.retrieval = CandidateRetrieval::kOracle;
  rerank_oracle.rerank.k = 5;
  EXPECT_THAT([&] { CheckLocalizerConfig(rerank_oracle); }, ::testing::ThrowsMessage<InputError>(HasSubstr("rerank")));
  LocalizerConfig copy_rig;
  copy_rig.mode = PoseMode::kCopy;
  copy_rig.rig.emplace();
  EXPECT_THAT([&] { CheckLocalizerConfig(copy_rig); }, ::testing::ThrowsMessage<InputError>(HasSubstr("--rig")));
  EXPECT_NO_THROW(CheckLocalizerConfig(LocalizerConfig{}));
}

}  // namespace
}  // namespace proca
