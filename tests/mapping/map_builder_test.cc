// Reference maps built by the real COLMAP 3.8 from the synthetic benchmark
// with its ground-truth poses held fixed.
#include "mapping/map_builder.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <map>
#include <iostream>
#include <sstream>

#include <Eigen/Geometry>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/input_error.h"
#include "dataset/cmu_dataset.h"
#include "dataset/synth/image_files.h"
#include "dataset/synth/scene_mesh.h"
#include "dataset/synth/synth.h"
#include "geometry/geodetic.h"
#include "mapping/colmap_database.h"
#include "mapping/colmap_model.h"
#include "mapping/two_view_geometry.h"
#include "support/temp_dir.h"
#include "support/tiny_benchmark.h"
#include "tiny_map_fixture.h"

namespace proca {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Median distance from the map's 3D points to the true static surfaces.
double MedianMeshDistance(const ReferenceMap& map, const fs::path& ply) {
  const synth::TriangleMesh mesh = synth::ReadScenePly(ply);
  std::vector<Eigen::Vector3d> xyz;
  for (const MapPoint& p : map.points) xyz.push_back(p.xyz);
  const std::vector<double> d = synth::MeshDistance(mesh).SortedDistances(xyz);
  if (d.empty()) return 1e9;
  std::cout << "point-to-mesh distance quantiles 10/25/50/75/90%:";
  for (double q : {0.1, 0.25, 0.5, 0.75, 0.9}) std::cout << ' ' << d[static_cast<std::size_t>(q * (d.size() - 1))];
  std::cout << " m\n";
  return d[d.size() / 2];
}

int MedianFeatures(const fs::path& map_dir) {
  const ColmapDatabase db = ColmapDatabase::Open(map_dir / "colmap" / "database.db", true);
  std::vector<std::size_t> counts;
  for (const ColmapDbImage& im : db.Images()) counts.push_back(db.NumKeypoints(im.id));
  if (counts.empty()) return 0;
  std::sort(counts.begin(), counts.end());
  return static_cast<int>(counts[counts.size() / 2]);
}


TEST_F(TinyMapTest, BuildsTheSliceMapBelowOnePixel) {
  const MapBuildReport& r = Report();
  MapBuildOptions o;
  o.out = MapDir();
  ASSERT_TRUE(r.complete);
  const int median = MedianFeatures(o.out);
  std::cout << "tiny slice 3: " << r.stats.images << " images, median " << median << " features, "
            << r.stats.points << " points, mean track " << r.stats.mean_track_length << ", reprojection "
            << r.stats.mean_reprojection_error_px << " px, " << r.seconds << " s\n";
  EXPECT_EQ(r.stats.images, 60u);
  EXPECT_GT(median, 250);  // 256x192 images; the 512x384 target is measured on `small`
  EXPECT_GT(r.stats.points, 1200u);  // >= 2,000 per 100 images
  EXPECT_GT(r.stats.mean_track_length, 2.5);
  EXPECT_LT(r.stats.mean_reprojection_error_px, 1.0);
  // Every step has its log; the store loads and matches the stats.
  for (const char* step : {"database", "features", "sequential_matching", "spatial_matching", "triangulation"}) {
    EXPECT_TRUE(fs::exists(o.out / "logs" / (std::string(step) + ".log"))) << step;
  }
  const ReferenceMap map = LoadReferenceMap(MapStorePath(o.out));
  EXPECT_EQ(map.cameras.size(), 2u);
  std::size_t with_point = 0;
  for (const MapImage& im : map.images) {
    EXPECT_EQ(im.descriptors.size(), im.keypoints.size() * 128);
    for (std::int32_t p : im.point_of_keypoint) with_point += p != kNoMapPoint;
  }
  EXPECT_EQ(with_point, r.stats.observations);
  // At 256x192 a pixel spans about 9 cm at 20 m, so the bound here is twice
  // the 0.05 m asked of the 512x384 `small` preset (measured below).
  const double mesh_m = MedianMeshDistance(map, Dataset() / "scene.ply");
  std::cout << "median distance of the 3D points to the scene mesh: " << mesh_m << " m\n";
  EXPECT_LE(mesh_m, 0.1);
}

// The matchers' two-view geometries as proca reads them (pair ids, match
// columns, E's layout): E fits its own inliers better than its transpose
// would, and the relative rotation and travel direction decomposed from it
// agree with the poses the map was triangulated from.
TEST_F(TinyMapTest, TwoViewGeometriesAgreeWithThePoses) {
  const ColmapModel model = ReadColmapModel(MapDir() / "colmap" / "sparse");
  const std::vector<TwoViewGeometry> pairs =
      ColmapDatabase::Open(MapDir() / "colmap" / "database.db", true).TwoViewGeometries();
  std::vector<double> rotation_deg, direction_deg;
  int calibrated = 0, better_than_transposed = 0;
  for (const TwoViewGeometry& g : pairs) {
    if (g.config != static_cast<int>(TwoViewConfig::kCalibrated)) continue;
    const ColmapImage &a = model.images.at(g.image_id1), &b = model.images.at(g.image_id2);
    std::vector<Eigen::Vector2d> x1, x2;
    for (const auto& [i1, i2] : g.matches) {
      const auto n1 = model.cameras.at(a.camera_id).ImageToNormalized(a.points2d.at(i1));
      const auto n2 = model.cameras.at(b.camera_id).ImageToNormalized(b.points2d.at(i2));
      ASSERT_TRUE(n1 && n2);
      x1.push_back(*n1);
      x2.push_back(*n2);
    }
    double fit = 0, transposed = 0;
    for (std::size_t k = 0; k < x1.size(); ++k) {
      fit += std::abs(x2[k].homogeneous().dot(g.essential * x1[k].homogeneous()));
      transposed += std::abs(x2[k].homogeneous().dot(g.essential.transpose() * x1[k].homogeneous()));
    }
    better_than_transposed += fit < transposed;
    ++calibrated;
    const std::optional<RelativePose> rel = RelativePoseFromEssential(g.essential, x1, x2);
    if (!rel) continue;
    const Eigen::Matrix3d truth = b.pose.Rotation() * a.pose.Rotation().transpose();
    rotation_deg.push_back(Eigen::AngleAxisd(rel->rotation * truth.transpose()).angle() * 180 / M_PI);
    const Eigen::Vector3d t = (b.pose.Translation() - truth * a.pose.Translation()).normalized();
    direction_deg.push_back(std::acos(std::clamp(t.dot(rel->translation), -1.0, 1.0)) * 180 / M_PI);
  }
  ASSERT_GE(rotation_deg.size(), 50u) << pairs.size() << " pairs in the database";
  std::sort(rotation_deg.begin(), rotation_deg.end());
  std::sort(direction_deg.begin(), direction_deg.end());
  std::cout << rotation_deg.size() << " calibrated pairs: relative rotation off by median "
            << rotation_deg[rotation_deg.size() / 2] << " deg, travel direction by "
            << direction_deg[direction_deg.size() / 2] << " deg; E fits better than its transpose on "
            << better_than_transposed << " of " << calibrated << "\n";
  EXPECT_GE(better_than_transposed, calibrated * 9 / 10);
  // 256x192 images: about 2 degrees (on `small`'s 512x384, 0.2-1).
  EXPECT_LT(rotation_deg[rotation_deg.size() / 2], 3.0);
  EXPECT_LT(direction_deg[direction_deg.size() / 2], 10.0);
}

TEST_F(TinyMapTest, ResumesAfterAnInterruption) {
  testing::TempDir out;
  MapBuildOptions o;
  o.out = out / "map";
  o.stop_after = "features";  // as if killed after feature extraction
  const MapBuildReport first = BuildMap(MapInputFromCmuSlice(Dataset(), 20), o);
  EXPECT_FALSE(first.complete);
  EXPECT_EQ(first.steps.size(), 2u);
  o.stop_after.clear();
  const MapBuildReport second = BuildMap(MapInputFromCmuSlice(Dataset(), 20), o);
  ASSERT_TRUE(second.complete);
  ASSERT_EQ(second.steps.size(), 6u);
  EXPECT_TRUE(second.steps[0].skipped);
  EXPECT_TRUE(second.steps[1].skipped);
  EXPECT_FALSE(second.steps[2].skipped);
  EXPECT_LT(second.stats.mean_reprojection_error_px, 1.0);
  // The same folder with other input is refused, not mixed.
  EXPECT_THAT([&] { BuildMap(MapInputFromCmuSlice(Dataset(), 3), o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("was built from other images, poses or cameras")));
}

// A reference image that matches nothing (here: noise, like a hedge or the
// sky) has keypoints but no observation in the model; the map keeps it
// without 3D points and says so, instead of failing at the store step.
TEST_F(TinyMapTest, AReferenceImageThatMatchesNothingIsKeptWithoutPoints) {
  testing::TempDir out;
  MapInput in = MapInputFromCmuSlice(Dataset(), 3);
  fs::create_directories(out / "db");
  for (const MapInputImage& im : in.images) fs::copy_file(in.image_dir / im.name, out / "db" / im.name);
  in.image_dir = out / "db";
  const std::string blank = in.images[7].name;
  const Camera& cam = in.cameras.at(in.images[7].camera);
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(cam.width()) * cam.height() * 3);
  std::uint32_t state = 12345;
  for (std::uint8_t& v : rgb) {
    state = state * 1664525u + 1013904223u;
    v = static_cast<std::uint8_t>(110 + (state >> 24) % 40);  // low-contrast noise: keypoints, no matches
  }
  synth::WriteRgbImage(in.image_dir / blank, cam.width(), cam.height(), rgb);
  MapBuildOptions o;
  o.out = out / "map";
  const MapBuildReport r = BuildMap(in, o);
  ASSERT_TRUE(r.complete);
  EXPECT_EQ(r.stats.images, in.images.size());
  EXPECT_THAT(r.stats.images_without_points, ::testing::Contains(blank));
  EXPECT_LT(r.stats.images_without_points.size(), 4u);
}

TEST_F(TinyMapTest, BadInputIsNamed) {
  testing::TempDir out;
  // An image with a pose but no file.
  MapInput in = MapInputFromCmuSlice(Dataset(), 3);
  in.images.push_back({"img_99999_c0_1301925321000000us.jpg", "c0", Pose()});
  MapBuildOptions o;
  o.out = out / "map";
  EXPECT_THAT([&] { BuildMap(in, o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("img_99999_c0_1301925321000000us.jpg: image listed with a pose does not exist")));
  // Intrinsics for another image size.
  MapInput wrong = MapInputFromCmuSlice(Dataset(), 3);
  wrong.cameras.at("c0") = wrong.cameras.at("c0").Rescaled(2 * wrong.cameras.at("c0").width(),
                                                           2 * wrong.cameras.at("c0").height());
  EXPECT_THAT([&] { BuildMap(wrong, o); }, ::testing::ThrowsMessage<InputError>(HasSubstr("(wrong intrinsics?)")));
  // A file that is not an image.
  testing::TempDir bad;
  MapInput garbage = MapInputFromCmuSlice(Dataset(), 3);
  fs::create_directories(bad / "db");
  for (const MapInputImage& im : garbage.images) fs::copy_file(garbage.image_dir / im.name, bad / "db" / im.name);
  garbage.image_dir = bad / "db";
  bad.Write("db/" + garbage.images.front().name, "garbage");
  EXPECT_THAT([&] { BuildMap(garbage, o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr(garbage.images.front().name + ": not a readable JPEG or PNG image")));
  // A missing COLMAP binary.
  setenv("PROCA_COLMAP", "/nonexistent/colmap", 1);
  EXPECT_THAT([&] { BuildMap(MapInputFromCmuSlice(Dataset(), 3), o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("COLMAP binary '/nonexistent/colmap' was not found")));
  unsetenv("PROCA_COLMAP");
  EXPECT_FALSE(fs::exists(MapStorePath(o.out)));
}

// The tiny slice is only 30 m long, so its GPS noise is kept at 0.5 m; the
// 2 m case is measured on `small` (118 m slices), see the README.
TEST(GpsMapTest, TinySliceAlignsToNoisyGps) {
  testing::TempDir dir;
  SynthOptions so = testing::TinyBenchmark(dir / "d", 5);
  so.gps_noise_m = 0.5;
  RenderSyntheticBenchmark(so);
  // The slice's reference images from gps.txt (which lists every image).
  {
    std::ifstream in(so.out / "gps.txt");
    std::ofstream out(dir / "gps3.txt");
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("slice3/database/", 0) == 0) out << line << "\n";
    }
  }
  MapBuildOptions o;
  o.out = dir / "map";
  o.mapper_threads = 1;  // with two threads a loaded machine now and then grows another model
  const MapInput input = MapInputFromGps(so.out / "slice3/database", dir / "gps3.txt", so.out / "intrinsics.txt");
  ASSERT_TRUE(input.gps_origin.has_value());
  const MapBuildReport r = BuildMap(input, o);
  ASSERT_TRUE(r.complete);
  EXPECT_GE(r.registered_images, 25u);  // the two cameras often reconstruct apart; at least one must
  // Against the ground truth, moved from the benchmark's ENU frame into the map's.
  std::ifstream cin(so.out / "conditions.json");
  const auto origin = nlohmann::json::parse(cin)["origin"];
  const LocalEnuFrame truth_frame({origin["latitude"], origin["longitude"], origin["altitude"]});
  const LocalEnuFrame map_frame(*input.gps_origin);
  std::map<std::string, Eigen::Vector3d> truth;
  for (const NamedPose& p : CmuDataset::Open(so.out).DatabasePoses(3)) {
    truth[p.name] = map_frame.ToEnu(truth_frame.ToGeodetic(p.pose.Center()));
  }
  const ReferenceMap map = LoadReferenceMap(MapStorePath(o.out));
  ASSERT_TRUE(map.enu_origin.has_value());
  std::vector<double> d;
  for (const MapImage& im : map.images) d.push_back((im.pose.Center() - truth.at(im.name)).norm());
  std::sort(d.begin(), d.end());
  std::cout << "GPS map: " << r.registered_images << " of " << input.images.size() << " registered, "
            << r.stats.points << " points, " << r.stats.mean_reprojection_error_px << " px; centres to ground truth: median "
            << d[d.size() / 2] << " m, max " << d.back() << " m; to GPS: median " << r.gps_median_m << " m\n";
  // Issue 4's target. COLMAP's mapper is not repeatable here (its aligned
  // models alone gave medians from 0.28 to 2.2 m); after the bundle
  // adjustment with GPS priors, four runs gave 0.189-0.194 m.
  EXPECT_LE(d[d.size() / 2], 1.0);
  EXPECT_LT(r.stats.mean_reprojection_error_px, 1.0);

  // Another GPS sigma re-runs the adjustment and the store only.
  o.adjustment.gps_sigma_m = 1.0;
  const MapBuildReport again = BuildMap(input, o);
  ASSERT_TRUE(again.complete);
  for (const MapBuildStep& st : again.steps) {
    EXPECT_EQ(st.skipped, st.name != "gps_adjustment" && st.name != "store") << st.name;
  }

  // --rig re-runs them too and ties each frame's c1 image to its c0 image:
  // one link per frame with both cameras in the map.
  o.rig = true;
  const MapBuildReport rigged = BuildMap(input, o);
  ASSERT_TRUE(rigged.complete);
  for (const MapBuildStep& st : rigged.steps) {
    EXPECT_EQ(st.skipped, st.name != "gps_adjustment" && st.name != "store") << st.name;
  }
  std::map<std::int64_t, int> cameras_of_frame;
  for (const MapImage& im : LoadReferenceMap(MapStorePath(o.out)).images) ++cameras_of_frame[ParseCmuImageName(im.name).index];
  int links = 0;
  for (const auto& [frame, n] : cameras_of_frame) links += n == 2;
  std::ifstream log_in(o.out / "logs" / "gps_adjustment.log");
  std::stringstream log;
  log << log_in.rdbuf();
  EXPECT_THAT(log.str(), ::testing::ContainsRegex("rig links " + std::to_string(links) + "[ ,;]"));
  // Every start that applies was adjusted: the mapper's poses as they are,
  // from the two-view geometries and the GPS heading, and — when some frame
  // has both cameras — restarted from the rig.
  EXPECT_THAT(log.str(), HasSubstr("starts adjusted: as is "));
  EXPECT_THAT(log.str(), HasSubstr(" vehicle "));
  EXPECT_EQ(log.str().find(" rig restart ") != std::string::npos, links > 0) << log.str();
}

TEST(GpsMapTest, TooFewPositionsAreRefused) {
  testing::TempDir dir;
  dir.Write("imgs/a.jpg", "x");
  const auto gps = dir.Write("gps.txt", "a.jpg 40.44 -79.99 230\n");
  const auto intr = dir.Write("intrinsics.txt", "cam PINHOLE 100 100 50 50 50 50\n");
  EXPECT_THAT([&] { MapInputFromGps(dir / "imgs", gps, intr); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("needs at least 3 GPS positions")));
  dir.Write("gps2.txt", "b.jpg 40.44 -79.99 230\n");
  EXPECT_THAT([&] { MapInputFromGps(dir / "imgs", dir / "gps2.txt", intr); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("gps2.txt:1: no image 'b.jpg'")));
}

// The tiny preset with three reference frames: a slice to read, not to map.
void RenderThreeFrames(const fs::path& out) {
  SynthOptions s;
  s.preset = "tiny";
  s.out = out;
  s.reference_frames = 3;
  s.train_frames = 2;
  RenderSyntheticBenchmark(s);
}

TEST(MapInputTest, ImageWithoutPoseIsNamed) {
  testing::TempDir dir;
  RenderThreeFrames(dir / "d");
  fs::copy_file(dir / "d/slice3/database" / fs::directory_iterator(dir / "d/slice3/database")->path().filename(),
                dir / "d/slice3/database/img_00777_c0_1301925321000000us.jpg");
  EXPECT_THAT([&] { MapInputFromCmuSlice(dir / "d", 3); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("no pose for image img_00777_c0_1301925321000000us.jpg")));
}

// The original CMU-Seasons' NVM models: the same images, cameras and poses
// as the slice's own ground truth, whether the names carry another
// machine's folders (Windows or absolute) or not; without intrinsics,
// VisualSfM's camera.
TEST(MapInputTest, AnNvmModelGivesTheSlicesPosesAndCameras) {
  testing::TempDir dir;
  RenderThreeFrames(dir / "d");
  const MapInput truth = MapInputFromCmuSlice(dir / "d", 3);
  const char* const folder[] = {"", "D:\\cmu\\slice3\\database\\", "/elsewhere/slice3/database/"};
  std::ostringstream nvm;
  nvm << "NVM_V3\n\n" << truth.images.size() << "\n";
  for (std::size_t i = 0; i < truth.images.size(); ++i) {
    const MapInputImage& im = truth.images[i];
    const Eigen::Quaterniond& q = im.pose.Quaternion();
    const Eigen::Vector3d c = im.pose.Center();
    nvm << folder[i % 3] << im.name << " 436.5 " << std::setprecision(17) << q.w()
        << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << c.x() << ' ' << c.y() << ' ' << c.z() << " 0 0\n";
  }
  nvm << "0\n\n0\n";
  const fs::path model = dir.Write("slice3.nvm", nvm.str());
  const MapInput in = MapInputFromNvm(dir / "d/slice3/database", model, dir / "d/intrinsics.txt");
  ASSERT_EQ(in.images.size(), truth.images.size());
  for (std::size_t i = 0; i < in.images.size(); ++i) {
    EXPECT_EQ(in.images[i].name, truth.images[i].name);
    EXPECT_EQ(in.images[i].camera, truth.images[i].camera);
    EXPECT_LT(in.images[i].pose.Quaternion().angularDistance(truth.images[i].pose.Quaternion()), 1e-12);
    EXPECT_LT((in.images[i].pose.Center() - truth.images[i].pose.Center()).norm(), 1e-9);
  }
  for (const auto& [key, camera] : truth.cameras) EXPECT_EQ(in.cameras.at(key), camera) << key;

  const MapInput plain = MapInputFromNvm(dir / "d/slice3/database", model, "");
  const Camera& first = plain.cameras.at(plain.images.front().camera);
  EXPECT_EQ(first.model(), CameraModel::kSimplePinhole);
  EXPECT_EQ(first.params(), (std::vector<double>{436.5, 0.5 * first.width(), 0.5 * first.height()}));
  std::string distorted = nvm.str();
  distorted.replace(distorted.find(" 0 0\n"), 5, " 0.1 0\n");
  EXPECT_THAT([&] { MapInputFromNvm(dir / "d/slice3/database", dir.Write("r.nvm", distorted), ""); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("has radial distortion 0.1")));
  EXPECT_THAT([&] { MapInputFromNvm(dir / "d/slice3/query", model, ""); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("slice3.nvm: no image '")));
}

// A measurement on a dataset you rendered, e.g. the small preset:
//   PROCA_MAP_DATASET=DIR PROCA_MAP_SLICES="4 10 20" [PROCA_MAP_KEEP=DIR] mapping_builder_tests
// checks the targets at 512x384: >= 1000 median features, <= 1 px, >= 2,000
// points per 100 images, median point-to-mesh distance <= 0.05 m.
TEST(MapBuilderMeasurement, GivenDatasetMeetsTheTargets) {
  const char* dataset = std::getenv("PROCA_MAP_DATASET");
  if (dataset == nullptr) GTEST_SKIP() << "set PROCA_MAP_DATASET to measure a rendered dataset";
  const char* slices_env = std::getenv("PROCA_MAP_SLICES");
  std::istringstream slices(slices_env ? slices_env : "");
  const char* keep = std::getenv("PROCA_MAP_KEEP");  // a folder to keep the maps in
  for (int slice; slices >> slice;) {
    testing::TempDir out;
    MapBuildOptions o;
    o.out = keep ? fs::path(keep) / ("slice" + std::to_string(slice)) : out / "map";
    const MapBuildReport r = BuildMap(MapInputFromCmuSlice(dataset, slice), o);
    const int median = MedianFeatures(o.out);
    const double mesh_m = MedianMeshDistance(LoadReferenceMap(MapStorePath(o.out)), fs::path(dataset) / "scene.ply");
    std::cout << "slice " << slice << ": " << r.stats.images << " images, median " << median << " features, "
              << r.stats.points << " points, mean track " << r.stats.mean_track_length << ", reprojection "
              << r.stats.mean_reprojection_error_px << " px, median mesh distance " << mesh_m << " m, "
              << r.seconds << " s (";
    for (const MapBuildStep& s : r.steps) std::cout << s.name << " " << s.seconds << " s; ";
    std::cout << ")" << std::endl;
    EXPECT_GE(median, 1000) << "slice " << slice;
    EXPECT_LE(r.stats.mean_reprojection_error_px, 1.0) << "slice " << slice;
    EXPECT_LE(mesh_m, 0.05) << "slice " << slice;
    EXPECT_GE(r.stats.points * 100, 2000 * r.stats.images) << "slice " << slice;
  }
}

}  // namespace
}  // namespace proca
