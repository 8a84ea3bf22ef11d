#include "mapping/map_builder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

#include "core/input_error.h"
#include "core/output_lock.h"
#include "core/text_io.h"
#include "dataset/camera_list_io.h"
#include "dataset/cmu_dataset.h"
#include "dataset/image_header.h"
#include "geometry/geodetic.h"
#include "mapping/colmap_database.h"
#include "mapping/colmap_model.h"
#include "mapping/colmap_runner.h"
#include "mapping/gps_adjustment.h"

namespace fs = std::filesystem;

namespace proca {
namespace {

// The rig frame of a CMU-Seasons image: its index and timestamp.
std::string RigFrameKey(const CmuImageName& n) { return std::to_string(n.index) + "_" + std::to_string(n.timestamp_us); }

// Rig frames from CMU-Seasons names: index and timestamp. Empty unless every
// name parses and some frame holds two cameras (other data has no rig).
std::map<std::string, std::string> CmuRigFrames(const std::vector<MapInputImage>& images) {
  std::map<std::string, std::string> out;
  std::map<std::string, int> count;
  for (const MapInputImage& im : images) {
    CmuImageName n;
    try {
      n = ParseCmuImageName(im.name);
    } catch (const InputError&) {
      return {};
    }
    const std::string key = RigFrameKey(n);
    out.emplace(im.name, key);
    ++count[key];
  }
  for (const auto& [key, n] : count) {
    if (n >= 2) return out;
  }
  return {};
}

// The rig of a finished map, keyed by the camera ids `models` give the same
// CMU cameras (c0, c1). Throws InputError for a map without two cameras.
std::map<std::uint32_t, Pose> RigFromMap(const fs::path& map_dir, const std::vector<ColmapModel>& models) {
  std::map<std::string, std::uint32_t> id_of_camera;
  for (const ColmapModel& m : models) {
    for (const auto& [id, im] : m.images) id_of_camera.emplace(CameraIdOfImage(im.name), im.camera_id);
  }
  const ReferenceMap map = LoadReferenceMap(MapStorePath(map_dir));
  std::vector<RigImage> images;
  for (const MapImage& im : map.images) {
    const CmuImageName n = ParseCmuImageName(im.name);
    const auto id = id_of_camera.find(n.camera_id);
    if (id == id_of_camera.end()) continue;
    images.push_back({RigFrameKey(n), id->second, im.pose});
  }
  std::map<std::uint32_t, Pose> rig = MeasureRig(images);
  if (rig.empty()) throw InputError(map_dir.string() + ": --rig-from needs a map holding two cameras of one frame");
  return rig;
}

// The map store's content from COLMAP models (sharing one database and one
// frame): cameras in key order, images and points of every model.
ReferenceMap MapFromModels(const std::vector<fs::path>& dirs, const ColmapDatabase& db,
                           const std::map<std::string, std::uint32_t>& camera_ids) {
  ReferenceMap map;
  std::unordered_map<std::uint32_t, std::uint32_t> camera_index;
  std::vector<ColmapModel> models;
  for (const fs::path& d : dirs) models.push_back(ReadColmapModel(d));
  for (const auto& [key, id] : camera_ids) {
    for (const ColmapModel& model : models) {
      const auto it = model.cameras.find(id);
      if (it == model.cameras.end()) continue;
      camera_index.emplace(id, static_cast<std::uint32_t>(map.cameras.size()));
      map.cameras.push_back({key, it->second});
      break;
    }
  }
  for (const ColmapModel& model : models) {
    std::unordered_map<std::uint64_t, std::int32_t> point_index;
    for (const auto& [id, p] : model.points3d) {
      point_index.emplace(id, static_cast<std::int32_t>(map.points.size()));
      map.points.push_back({p.xyz, p.rgb, static_cast<float>(p.error), {}});
    }
    std::unordered_map<std::uint32_t, std::uint32_t> image_index;
    for (const auto& [id, im] : model.images) {
      MapImage mi;
      mi.name = im.name;
      mi.camera = camera_index.at(im.camera_id);
      mi.pose = im.pose;
      mi.keypoints = db.Keypoints(id);
      std::size_t rows = 0;
      mi.descriptors = db.Descriptors(id, &rows);
      // An image COLMAP could not match (a hedge, the sky, a blank wall) is
      // written with no observations at all; it stays in the map without
      // 3D points. Any other count that differs is a broken model.
      const bool unobserved = im.points2d.empty();
      if (rows != mi.keypoints.size() || (!unobserved && im.points2d.size() != mi.keypoints.size())) {
        throw InputError::InFile(db.Path(), "keypoints of " + im.name + " (" + std::to_string(mi.keypoints.size()) +
                                                ") disagree with the model's " + std::to_string(im.points2d.size()) +
                                                " points");
      }
      mi.point_of_keypoint.assign(mi.keypoints.size(), kNoMapPoint);
      for (std::size_t k = 0; k < im.point3d_ids.size(); ++k) {
        if (im.point3d_ids[k] != kNoPoint3D) mi.point_of_keypoint[k] = point_index.at(im.point3d_ids[k]);
      }
      image_index.emplace(id, static_cast<std::uint32_t>(map.images.size()));
      map.images.push_back(std::move(mi));
    }
    for (const auto& [id, p] : model.points3d) {
      MapPoint& mp = map.points[static_cast<std::size_t>(point_index.at(id))];
      for (const ColmapTrackElement& e : p.track) mp.track.push_back({image_index.at(e.image_id), e.point2d_idx});
    }
  }
  return map;
}

// What every step of one build reads: the input, in the id order COLMAP is
// given, and the map folder's paths.
struct MapBuild {
  const MapInput& input;
  const MapBuildOptions& options;
  // Ids: cameras in key order, images in name order (image i has id i + 1),
  // fixed before COLMAP sees them so that every later step agrees
  // (docs/colmap.md).
  std::map<std::string, std::uint32_t> camera_ids;
  std::vector<const MapInputImage*> sorted;
  fs::path logs, work, db_path, sparse;
  fs::path model_dir;  // the triangulated model (known poses) or the aligned models (GPS)
  std::string threads;
};

MapBuild PlanBuild(const MapInput& input, const MapBuildOptions& options) {
  MapBuild b{input, options, {}, {}, options.out / "logs", options.out / "colmap", {}, {}, {}, std::to_string(options.threads)};
  for (const auto& [key, cam] : input.cameras) {
    b.camera_ids.emplace(key, static_cast<std::uint32_t>(b.camera_ids.size() + 1));
  }
  for (const MapInputImage& im : input.images) b.sorted.push_back(&im);
  std::sort(b.sorted.begin(), b.sorted.end(), [](auto* l, auto* r) { return l->name < r->name; });
  b.db_path = b.work / "database.db";
  b.sparse = b.work / "sparse";
  b.model_dir = input.HasPoses() ? b.sparse : b.work / "aligned";
  if (!options.provided_model.empty()) {
    b.model_dir = options.provided_model;
    b.db_path = options.provided_database;
  }
  return b;
}

// A map folder belongs to one input: resuming with other images, poses or
// cameras would silently mix two maps. The first build records the input in
// logs/input.txt (its last line the image folder, see MapImageDir).
void CheckOrRecordInput(const MapBuild& b) {
  std::ostringstream fp;
  for (const auto& [key, cam] : b.input.cameras) {
    fp << key << ' ' << CameraModelName(cam.model()) << ' ' << cam.width() << ' ' << cam.height();
    for (double p : cam.params()) fp << ' ' << FormatDouble(p);
    fp << '\n';
  }
  for (const MapInputImage* im : b.sorted) {
    const Eigen::Quaterniond& q = im->pose.Quaternion();
    fp << im->name << ' ' << im->camera << ' ' << FormatDouble(q.w()) << ' ' << FormatDouble(q.x()) << ' '
       << FormatDouble(q.y()) << ' ' << FormatDouble(q.z()) << ' ' << FormatDouble(im->pose.Translation().x())
       << ' ' << FormatDouble(im->pose.Translation().y()) << ' ' << FormatDouble(im->pose.Translation().z())
       << ' ' << FormatDouble(im->gps_enu.x()) << ' ' << FormatDouble(im->gps_enu.y()) << ' '
       << FormatDouble(im->gps_enu.z()) << '\n';
  }
  fp << b.input.image_dir.string() << '\n';
  const fs::path input_file = b.logs / "input.txt";
  if (!fs::exists(input_file)) {
    WriteFileAtomically(input_file, fp.str());
  } else if (ReadWholeFile(input_file) != fp.str()) {
    throw InputError::InFile(b.options.out.string(), "was built from other images, poses or cameras; "
                                                     "use a new map folder (or delete this one)");
  }
}

// A step's output under a temporary name: started afresh, put in place
// whole by Publish, and removed (with SQLite's companion files) if the
// step fails. An interrupted step leaves nothing half-written under the
// final name (the next run starts it afresh); a failed one leaves no
// temporary either.
class PartialOutput {
 public:
  enum Kind { kFile, kFolder };
  PartialOutput(fs::path path, Kind kind) : path_(std::move(path)) {
    Remove();
    if (kind == kFolder) fs::create_directories(path_);
  }
  ~PartialOutput() { Remove(); }
  PartialOutput(const PartialOutput&) = delete;
  PartialOutput& operator=(const PartialOutput&) = delete;

  const fs::path& path() const { return path_; }
  // Replaces `final_path` by the finished output.
  void Publish(const fs::path& final_path) {
    std::error_code ec;
    fs::remove_all(final_path, ec);
    fs::rename(path_, final_path);
    Remove();  // SQLite's companions, if any are left
  }

 private:
  void Remove() const {
    std::error_code ec;
    fs::remove_all(path_, ec);
    for (const char* companion : {"-journal", "-wal", "-shm"}) fs::remove(path_.string() + companion, ec);
  }
  fs::path path_;
};

void CreateDatabase(const MapBuild& b, const fs::path& log) {
  PartialOutput partial(b.work / "database.db.partial", PartialOutput::kFile);
  RunColmap("database_creator", {"--database_path", partial.path().string()}, log);
  {
    ColmapDatabase db = ColmapDatabase::Open(partial.path(), false);
    db.Begin();
    for (const auto& [key, id] : b.camera_ids) db.AddCamera(id, b.input.cameras.at(key));
    for (std::size_t i = 0; i < b.sorted.size(); ++i) {
      db.AddImage(static_cast<std::uint32_t>(i + 1), b.sorted[i]->name, b.camera_ids.at(b.sorted[i]->camera),
                  b.input.HasPoses() ? b.sorted[i]->pose.Center() : b.sorted[i]->gps_enu);
    }
    db.Commit();
  }
  partial.Publish(b.db_path);
}

void ExtractFeatures(const MapBuild& b, const fs::path& log) {
  // Images already in the database keep their ids and cameras; an
  // interrupted extraction resumes where it stopped. Only the listed
  // images: the folder may hold others (queries, say) that COLMAP would
  // otherwise add to the map with cameras of its own.
  std::string list;
  for (const MapInputImage* im : b.sorted) list += im->name + "\n";
  WriteFileAtomically(b.work / "image-list.txt", list);
  RunColmap("feature_extractor",
            {"--database_path", b.db_path.string(), "--image_path", b.input.image_dir.string(), "--image_list_path",
             (b.work / "image-list.txt").string(), "--SiftExtraction.use_gpu", "0", "--SiftExtraction.num_threads",
             b.threads},
            log);
  const ColmapDatabase db = ColmapDatabase::Open(b.db_path, true);
  for (const ColmapDbImage& im : db.Images()) {
    if (db.NumKeypoints(im.id) == 0) {
      throw InputError::InFile((b.input.image_dir / im.name).string(),
                               "COLMAP found no features (unreadable or blank image?)");
    }
  }
}

void MatchSequential(const MapBuild& b, const fs::path& log) {
  RunColmap("sequential_matcher",
            {"--database_path", b.db_path.string(), "--SiftMatching.use_gpu", "0", "--SiftMatching.num_threads",
             b.threads, "--SequentialMatching.overlap", std::to_string(b.options.sequential_overlap)},
            log);
}

void MatchSpatial(const MapBuild& b, const fs::path& log) {
  RunColmap("spatial_matcher",
            {"--database_path", b.db_path.string(), "--SiftMatching.use_gpu", "0", "--SiftMatching.num_threads",
             b.threads, "--SpatialMatching.is_gps", "0", "--SpatialMatching.max_num_neighbors",
             std::to_string(b.options.spatial_neighbors), "--SpatialMatching.max_distance",
             std::to_string(b.options.spatial_max_distance_m)},
            log);
}

// Known poses: the points triangulated with every pose held fixed.
void TriangulateAtKnownPoses(const MapBuild& b, const fs::path& log) {
  ColmapModel poses;
  for (const auto& [key, id] : b.camera_ids) poses.cameras.emplace(id, b.input.cameras.at(key));
  for (std::size_t i = 0; i < b.sorted.size(); ++i) {
    ColmapImage im;
    im.id = static_cast<std::uint32_t>(i + 1);
    im.camera_id = b.camera_ids.at(b.sorted[i]->camera);
    im.name = b.sorted[i]->name;
    im.pose = b.sorted[i]->pose;
    poses.images.emplace(im.id, im);
  }
  WriteColmapModel(b.work / "poses", poses, ColmapModelFormat::kText);
  PartialOutput partial(b.work / "sparse.partial", PartialOutput::kFolder);
  RunColmap("point_triangulator",
            {"--database_path", b.db_path.string(), "--image_path", b.input.image_dir.string(), "--input_path",
             (b.work / "poses").string(), "--output_path", partial.path().string(), "--clear_points", "1",
             "--Mapper.ba_refine_focal_length", "0", "--Mapper.ba_refine_principal_point", "0",
             "--Mapper.ba_refine_extra_params", "0", "--Mapper.num_threads", b.threads},
            log);
  partial.Publish(b.sparse);
}

// GPS maps: COLMAP's incremental mapper, in as many models as it makes.
void ReconstructIncrementally(const MapBuild& b, const fs::path& log) {
  PartialOutput partial(b.work / "mapper.partial", PartialOutput::kFolder);
  const int threads = b.options.mapper_threads > 0 ? b.options.mapper_threads : b.options.threads;
  RunColmap("mapper",
            {"--database_path", b.db_path.string(), "--image_path", b.input.image_dir.string(), "--output_path",
             partial.path().string(), "--Mapper.ba_refine_focal_length", "0", "--Mapper.ba_refine_principal_point", "0",
             "--Mapper.ba_refine_extra_params", "0", "--Mapper.num_threads", std::to_string(threads)},
            log);
  partial.Publish(b.work / "mapper");
}

// The sub-folders of `dir`, in name order.
std::vector<fs::path> SubFolders(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (e.is_directory()) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Every model of the mapper with enough images is aligned to the GPS
// positions; they then share the ENU frame.
void AlignModelsToGps(const MapBuild& b, const fs::path& log) {
  std::ostringstream ref;
  for (const MapInputImage* im : b.sorted) {
    ref << im->name << ' ' << FormatDouble(im->gps_enu.x()) << ' ' << FormatDouble(im->gps_enu.y()) << ' '
        << FormatDouble(im->gps_enu.z()) << '\n';
  }
  WriteFileAtomically(b.work / "gps-enu.txt", ref.str());
  PartialOutput partial(b.work / "aligned.partial", PartialOutput::kFolder);
  const std::vector<fs::path> mapped = SubFolders(b.work / "mapper");
  int aligned = 0;
  WriteFileAtomically(log, "");  // the per-model logs follow
  for (const fs::path& m : mapped) {
    if (ReadColmapModel(m).images.size() < 3) continue;
    const fs::path dst = partial.path() / m.filename();
    fs::create_directories(dst);
    const fs::path one_log = b.logs / ("alignment-" + m.filename().string() + ".log");
    RunColmap("model_aligner",
              {"--input_path", m.string(), "--output_path", dst.string(), "--ref_images_path",
               (b.work / "gps-enu.txt").string(), "--ref_is_gps", "0", "--alignment_type", "custom",
               "--robust_alignment", "1", "--robust_alignment_max_error",
               std::to_string(b.options.alignment_max_error_m)},
              one_log);
    if (fs::exists(dst / "images.bin")) {
      ++aligned;
    } else {
      std::error_code ec;
      fs::remove_all(dst, ec);  // too few GPS inliers: this part is left out
    }
  }
  if (aligned == 0) {
    throw InputError::InFile(b.logs.string(), mapped.empty()
                                                  ? "COLMAP's mapper reconstructed nothing (too few matches?)"
                                                  : "no reconstructed model could be aligned to the GPS positions");
  }
  partial.Publish(b.model_dir);
}

// The adjustment's settings go into its marker: changing them re-runs it.
std::string GpsAdjustmentSettings(const MapBuild& b) {
  const MapBuildOptions& options = b.options;
  if (!options.gps_adjustment) return "gps_adjustment off\n";
  return "gps_adjustment sigma " + FormatDouble(options.adjustment.gps_sigma_m) + " path " +
         FormatDouble(options.adjustment.path_sigma_m) +
         (options.rig ? " rig" + (options.rig_from.empty() ? "" : " from " + options.rig_from.string()) : "") +
         (options.vehicle_start ? " vehicle" : "") + "\n";
}

// The adjustment's one-line account, for its log and the map report.
std::string GpsAdjustmentSummary(const GpsAdjustmentReport& r) {
  std::ostringstream msg;
  msg << "models " << r.models << " (" << r.models_left_out << " left out), images " << r.images << ", rig links "
      << r.rig_links << "; starts adjusted:";
  for (const auto& [name, median] : r.final_median_by_start_m) msg << ' ' << name << ' ' << median << " m";
  msg << " from GPS; kept " << r.start;
  if (r.vehicle_started > 0) msg << " (" << r.vehicle_started << " images from the two-view geometries)";
  msg << ", points " << r.points_before << " -> " << r.points_after << ", observations " << r.observations_after
      << ", mean error " << r.mean_error_px << " px; centres to GPS: median " << r.start_median_m
      << " m at the start, " << r.final_median_m << " m adjusted\n";
  return msg.str();
}

// The aligned models into one GPS-adjusted model (gps_adjustment.h); with
// the adjustment off, an empty folder (the store then takes the aligned
// models).
void AdjustToGps(const MapBuild& b, const fs::path& log) {
  const MapBuildOptions& options = b.options;
  PartialOutput partial(b.work / "adjusted.partial", PartialOutput::kFile);
  if (options.gps_adjustment) {
    std::vector<ColmapModel> models;
    for (const fs::path& d : SubFolders(b.model_dir)) models.push_back(ReadColmapModel(d));
    std::map<std::string, Eigen::Vector3d> gps;
    for (const MapInputImage& im : b.input.images) gps.emplace(im.name, im.gps_enu);
    GpsAdjustmentOptions adjustment = options.adjustment;
    adjustment.threads = options.threads;
    if (options.rig) adjustment.frame_of_image = CmuRigFrames(b.input.images);
    if (options.rig && !options.rig_from.empty()) adjustment.rig_calibration = RigFromMap(options.rig_from, models);
    if (options.vehicle_start) adjustment.two_view = ColmapDatabase::Open(b.db_path, true).TwoViewGeometries();
    GpsAdjustmentReport report;
    const ColmapModel adjusted = AdjustModelsToGps(models, gps, adjustment, &report);
    WriteColmapModel(partial.path(), adjusted, ColmapModelFormat::kBinary);
    WriteFileAtomically(log, GpsAdjustmentSummary(report));
  } else {
    fs::create_directories(partial.path());
    WriteFileAtomically(log, "off (--no-gps-adjustment)\n");
  }
  partial.Publish(b.work / "adjusted");
}

// One model when the poses are known; in GPS mode the adjusted model, or
// every aligned model (the two cameras of a rig often reconstruct
// separately) when the adjustment is off.
void StoreMap(const MapBuild& b, const fs::path& /*log*/) {
  std::vector<fs::path> models;
  if (b.input.HasPoses()) {
    models.push_back(b.model_dir);
  } else if (fs::exists(b.work / "adjusted" / "images.bin")) {
    models.push_back(b.work / "adjusted");
  } else {
    models = SubFolders(b.model_dir);
  }
  ReferenceMap map = MapFromModels(models, ColmapDatabase::Open(b.db_path, true), b.camera_ids);
  map.enu_origin = b.input.HasPoses() ? b.options.enu_origin : b.input.gps_origin;
  SaveReferenceMap(MapStorePath(b.options.out), map);
}

// The map store from a provided model and database (MapBuildOptions::
// provided_model): the model's cameras keyed by the input's camera of their
// images, image names reduced to file names (the input's), points and
// features as they are.
void StoreProvidedMap(const MapBuild& b, const fs::path& log) {
  const ColmapModel model = ReadColmapModel(b.model_dir);
  std::map<std::string, const MapInputImage*> input_of_name;
  for (const MapInputImage& im : b.input.images) input_of_name.emplace(fs::path(im.name).filename().string(), &im);
  std::map<std::string, std::uint32_t> camera_ids;
  for (const auto& [id, im] : model.images) {
    const std::string name = fs::path(im.name).filename().string();
    const auto it = input_of_name.find(name);
    if (it == input_of_name.end()) {
      throw InputError::InFile(b.model_dir.string(), "holds image " + im.name + ", which is not a reference image of " +
                                                         b.input.image_dir.string());
    }
    const auto [at, added] = camera_ids.emplace(it->second->camera, im.camera_id);
    if (!added && at->second != im.camera_id) {
      throw InputError::InFile(b.model_dir.string(), "gives the images of camera " + it->second->camera +
                                                         " two COLMAP cameras (" + std::to_string(at->second) +
                                                         " and " + std::to_string(im.camera_id) + ")");
    }
  }
  ReferenceMap map = MapFromModels({b.model_dir}, ColmapDatabase::Open(b.db_path, true), camera_ids);
  for (MapImage& im : map.images) im.name = fs::path(im.name).filename().string();
  map.enu_origin = b.options.enu_origin;
  SaveReferenceMap(MapStorePath(b.options.out), map);
  WriteFileAtomically(log, "provided model " + b.model_dir.string() + " (" + std::to_string(model.images.size()) +
                               " images, " + std::to_string(model.points3d.size()) + " points), database " +
                               b.db_path.string() + "\n");
}

// A given ENU origin goes into the store's marker: giving one later
// re-stores the map with it.
std::string StoreSettings(const MapBuild& b) {
  const std::optional<GeodeticPoint>& origin = b.options.enu_origin;
  if (!origin) return "store\n";
  return "store\norigin " + FormatDouble(origin->latitude_deg) + " " + FormatDouble(origin->longitude_deg) + " " +
         FormatDouble(origin->altitude_m) + "\n";
}

// One step of a build: its name (of its marker logs/NAME.done and its log
// logs/NAME.log), what it runs, and the settings its marker holds where
// they can change between runs of one map folder (null: the name alone).
struct StepSpec {
  const char* name;
  void (*run)(const MapBuild&, const fs::path& log);
  std::string (*settings)(const MapBuild&) = nullptr;
};

const std::vector<StepSpec> kPosedSteps = {
    {"database", CreateDatabase},          {"features", ExtractFeatures},
    {"sequential_matching", MatchSequential}, {"spatial_matching", MatchSpatial},
    {"triangulation", TriangulateAtKnownPoses}, {"store", StoreMap, StoreSettings},
};
// The provided model's store records what it was read from: a changed
// model or database is read again.
std::string ProvidedSettings(const MapBuild& b) {
  return StoreSettings(b) + "provided " + std::to_string(FolderFingerprint(b.model_dir)) + " " +
         std::to_string(FileFingerprint(b.db_path)) + "\n";
}
const std::vector<StepSpec> kProvidedSteps = {{"store", StoreProvidedMap, ProvidedSettings}};
const std::vector<StepSpec> kGpsSteps = {
    {"database", CreateDatabase},
    {"features", ExtractFeatures},
    {"sequential_matching", MatchSequential},
    {"spatial_matching", MatchSpatial},
    {"reconstruction", ReconstructIncrementally},
    {"alignment", AlignModelsToGps},
    {"gps_adjustment", AdjustToGps, GpsAdjustmentSettings},
    {"store", StoreMap},
};

// The finished map's statistics into the report; for GPS maps also how far
// the camera centres ended from the GPS positions.
void SummarizeMap(const MapBuild& b, MapBuildReport* report) {
  const ReferenceMap map = LoadReferenceMap(MapStorePath(b.options.out));
  report->stats = ComputeMapStats(map);
  report->registered_images = map.images.size();
  if (b.input.HasPoses()) return;
  std::unordered_map<std::string, Eigen::Vector3d> gps;
  for (const MapInputImage& im : b.input.images) gps.emplace(im.name, im.gps_enu);
  std::vector<double> d;
  for (const MapImage& im : map.images) d.push_back((im.pose.Center() - gps.at(im.name)).norm());
  if (!d.empty()) {
    std::sort(d.begin(), d.end());
    report->gps_median_m = d[d.size() / 2];
    report->gps_max_m = d.back();
  }
  std::ifstream in(b.logs / "gps_adjustment.log");
  std::getline(in, report->gps_adjustment);
}

}  // namespace

fs::path MapStorePath(const fs::path& map_dir) { return map_dir / "map.proca"; }

fs::path MapStoreOf(const fs::path& map_dir_or_store) {
  return fs::is_directory(map_dir_or_store) ? MapStorePath(map_dir_or_store) : map_dir_or_store;
}

ReferenceMap ReferenceMap::Load(const fs::path& map_dir_or_store) {
  return LoadReferenceMap(MapStoreOf(map_dir_or_store));
}

fs::path MapImageDir(const fs::path& map_dir) {
  // The last line of the input fingerprint (see BuildMap).
  const fs::path input = map_dir / "logs" / "input.txt";
  std::ifstream in(input);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  if (last.empty()) throw InputError::InFile(input.string(), "does not record the reference image folder (give --images DIR)");
  return last;
}

MapBuildReport BuildMap(const MapInput& input, const MapBuildOptions& options,
                        const std::function<void(int, int, const std::string&)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  CheckMapInputImages(input);
  // Checked before the map folder is created, so a wrong path leaves nothing behind.
  const bool provided = !options.provided_model.empty();
  if (provided != !options.provided_database.empty()) {
    throw InputError("a provided map needs both its COLMAP model and its database");
  }
  if (provided && !fs::is_directory(options.provided_model)) {
    throw InputError::InFile(options.provided_model.string(), "provided COLMAP model folder not found");
  }
  if (provided && !fs::is_regular_file(options.provided_database)) {
    throw InputError::InFile(options.provided_database.string(), "provided COLMAP database not found");
  }
  if (options.enu_origin && !input.HasPoses()) {
    throw InputError("--origin is for maps from known poses; a GPS map's ENU origin comes from its GPS file");
  }
  if (options.enu_origin) LocalEnuFrame check(*options.enu_origin);  // throws for an invalid point
  const MapBuild build = PlanBuild(input, options);
  std::error_code ec;
  fs::create_directories(build.logs, ec);
  fs::create_directories(build.work, ec);
  if (ec) throw InputError::InFile(options.out.string(), "cannot create map folder: " + ec.message());
  // One build per map folder: two would share COLMAP's database and logs.
  const OutputLock lock(build.logs / "build.lock", "map " + options.out.string());
  CheckOrRecordInput(build);

  MapBuildReport report;
  const std::vector<StepSpec>& steps = provided ? kProvidedSteps : input.HasPoses() ? kPosedSteps : kGpsSteps;
  // A step that runs invalidates the ones after it (a map built by an older
  // proca, without a step added since, re-runs from that step on).
  bool rerun_rest = false;
  for (std::size_t si = 0; si < steps.size(); ++si) {
    const StepSpec& step = steps[si];
    const fs::path marker = build.logs / (std::string(step.name) + ".done");
    const std::string settings = step.settings ? step.settings(build) : std::string(step.name) + "\n";
    MapBuildStep record{step.name, 0, !rerun_rest && fs::exists(marker) && ReadWholeFile(marker) == settings};
    if (!record.skipped && !rerun_rest) {
      for (std::size_t later = si + 1; later < steps.size(); ++later) {
        fs::remove(build.logs / (std::string(steps[later].name) + ".done"), ec);
      }
      rerun_rest = true;
    }
    if (progress) progress(static_cast<int>(si) + 1, static_cast<int>(steps.size()), step.name);
    const auto ts = std::chrono::steady_clock::now();
    if (!record.skipped) {
      step.run(build, build.logs / (std::string(step.name) + ".log"));
      WriteFileAtomically(marker, settings);
    }
    record.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
    report.steps.push_back(record);
    if (record.name == options.stop_after) break;
  }
  report.complete = fs::exists(build.logs / "store.done");
  if (report.complete) SummarizeMap(build, &report);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace proca
