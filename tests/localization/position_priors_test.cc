#include "localization/position_priors.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

using ::testing::HasSubstr;

TEST(PositionPriorsTest, MapFrameLinesWithAndWithoutARadius) {
  testing::TempDir dir;
  dir.Write("p.txt", "# name x y z [radius]\nq/a.jpg 1 2 3\n\nb.jpg -4 5.5 6 2.5\n");
  const auto priors = ReadPositionPriors(dir / "p.txt", 10, false, std::nullopt);
  ASSERT_EQ(priors.size(), 2u);
  EXPECT_EQ(priors.at("a.jpg").centre, Eigen::Vector3d(1, 2, 3));  // by file name
  EXPECT_DOUBLE_EQ(priors.at("a.jpg").radius_m, 10);
  EXPECT_DOUBLE_EQ(priors.at("b.jpg").radius_m, 2.5);
  EXPECT_EQ(priors.at("b.jpg").last_fix, "file");
}

TEST(PositionPriorsTest, Wgs84LinesArePutIntoTheMapsEnuFrame) {
  testing::TempDir dir;
  const GeodeticPoint origin{40.44, -79.99, 250};
  const LocalEnuFrame frame(origin);
  const GeodeticPoint there = frame.ToGeodetic({30, -40, 2});
  char line[200];
  std::snprintf(line, sizeof line, "a.jpg %.10f %.10f %.4f\n", there.latitude_deg, there.longitude_deg,
                there.altitude_m);
  dir.Write("p.txt", line);
  const auto priors = ReadPositionPriors(dir / "p.txt", 10, true, origin);
  EXPECT_NEAR((priors.at("a.jpg").centre - Eigen::Vector3d(30, -40, 2)).norm(), 0, 1e-3);
  try {
    ReadPositionPriors(dir / "p.txt", 10, true, std::nullopt);
    ADD_FAILURE() << "WGS84 priors without an ENU origin";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("geo-referenced map"));
  }
}

TEST(PositionPriorsTest, BadLinesAreNamed) {
  testing::TempDir dir;
  const auto fails = [&](const std::string& text, const std::string& message, bool wgs84 = false) {
    dir.Write("p.txt", text);
    try {
      ReadPositionPriors(dir / "p.txt", 10, wgs84, GeodeticPoint{40, -80, 0});
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(message)) << text;
    }
  };
  const std::string file = (dir / "p.txt").string();
  fails("a.jpg 1 2\n", file + ":1:");
  fails("a.jpg 1 2 3\nb.jpg 1 2 x\n", file + ":2:");
  fails("a.jpg 1 2 3 0\n", "radius must be above 0");
  fails("a.jpg 1 2 3\nx/a.jpg 4 5 6\n", "a second prior for a.jpg");
  fails("# nothing\n", "holds no prior");
  fails("a.jpg 95 0 0\n", "latitude must be within", true);
}

}  // namespace
}  // namespace proca
