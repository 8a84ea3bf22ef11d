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

const std::vector<std::string> kPosedSteps = {"database",         "features",      "sequential_matching",
                                              "spatial_matching", "triangulation", "store"};
const std::vector<std::string> kGpsSteps = {"database",         "features",       "sequential_matching",
                                            "spatial_matching", "reconstruction", "alignment",
                                            "gps_adjustment",   "store"};

void CheckImages(const MapInput& input) {
  if (input.images.empty()) throw InputError("no reference images to map");
  std::error_code ec;
  for (const MapInputImage& im : input.images) {
    const fs::path p = input.image_dir / im.name;
    if (!fs::is_regular_file(p, ec)) {
      throw InputError::InFile(p.string(), "image listed with a pose does not exist");
    }
    if (fs::file_size(p, ec) == 0) throw InputError::InFile(p.string(), "image file is empty");
    const auto cam = input.cameras.find(im.camera);
    if (cam == input.cameras.end()) throw InputError("image " + im.name + " has no camera '" + im.camera + "'");
    const ImageFileCheck check = CheckImageFile(p);
    const std::optional<ImageSize>& size = check.size;
    if (!size) throw InputError::InFile(p.string(), "not a readable JPEG or PNG image");
    if (!check.complete) throw InputError::InFile(p.string(), "image file is cut short (truncated)");
    if (size->width != cam->second.width() || size->height != cam->second.height()) {
      throw InputError::InFile(p.string(), "image is " + std::to_string(size->width) + "x" +
                                               std::to_string(size->height) + " but its camera '" + im.camera +
                                               "' is " + std::to_string(cam->second.width()) + "x" +
                                               std::to_string(cam->second.height()) + " (wrong intrinsics?)");
    }
  }
}

bool IsImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png";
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
        throw InputError("keypoints of " + im.name + " in the COLMAP database disagree with the model");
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

}  // namespace

fs::path MapStorePath(const fs::path& map_dir) { return map_dir / "map.proca"; }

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

MapInput MapInputFromCmuSlice(const fs::path& dataset, int slice_number) {
  const CmuDataset ds = CmuDataset::Open(dataset);
  const CmuSlice& slice = ds.Slice(slice_number);
  MapInput in;
  in.image_dir = slice.DatabaseDir();
  std::set<std::string> posed;
  for (const NamedPose& p : ds.DatabasePoses(slice_number)) {
    const std::string cam = CameraIdOfImage(p.name);
    in.cameras.emplace(cam, ds.CameraOfImage(p.name));
    in.images.push_back({p.name, cam, p.pose});
    posed.insert(p.name);
  }
  std::error_code ec;
  if (fs::is_directory(in.image_dir, ec)) {
    for (const fs::directory_entry& e : fs::directory_iterator(in.image_dir)) {
      const std::string name = e.path().filename().string();
      if (e.is_regular_file() && IsImageFile(e.path()) && posed.count(name) == 0) {
        throw InputError::InFile(slice.GroundTruthFile().string(), "no pose for image " + name);
      }
    }
  }
  CheckImages(in);
  return in;
}

MapInput MapInputFromColmapModel(const fs::path& image_dir, const fs::path& model_dir) {
  const ColmapModel model = ReadColmapModel(model_dir);
  MapInput in;
  in.image_dir = image_dir;
  for (const auto& [id, cam] : model.cameras) in.cameras.emplace(std::to_string(id), cam);
  for (const auto& [id, im] : model.images) in.images.push_back({im.name, std::to_string(im.camera_id), im.pose});
  CheckImages(in);
  return in;
}

MapInput MapInputFromGps(const fs::path& image_dir, const fs::path& gps_file, const fs::path& intrinsics) {
  MapInput in;
  in.image_dir = image_dir;
  const std::vector<NamedCamera> cameras = ReadCameraList(intrinsics);
  if (cameras.empty()) throw InputError::InFile(intrinsics.string(), "no cameras listed");
  for (const NamedCamera& c : cameras) in.cameras.emplace(c.name, c.camera);
  // Bare file names are looked up among the images in the folder.
  std::map<std::string, std::string> by_basename;
  std::error_code ec;
  if (!fs::is_directory(image_dir, ec)) throw InputError::InFile(image_dir.string(), "image folder does not exist");
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(image_dir)) {
    if (e.is_regular_file() && IsImageFile(e.path())) {
      by_basename.emplace(e.path().filename().string(), fs::relative(e.path(), image_dir).string());
    }
  }
  TextRecordReader r(gps_file);
  std::optional<LocalEnuFrame> enu;
  std::set<std::string> seen;
  while (r.Next()) {
    r.ExpectFields(4, "name latitude longitude altitude");
    GeodeticPoint g{r.Double(1, "latitude"), r.Double(2, "longitude"), r.Double(3, "altitude")};
    if (std::abs(g.latitude_deg) > 90 || std::abs(g.longitude_deg) > 180) r.Fail("latitude or longitude out of range");
    std::string name(r.Field(0));
    if (!fs::exists(image_dir / name, ec)) {
      const auto it = by_basename.find(fs::path(name).filename().string());
      if (it == by_basename.end()) r.Fail("no image '" + name + "' in " + image_dir.string());
      name = it->second;
    }
    if (!seen.insert(name).second) r.Fail("image '" + name + "' listed twice");
    if (!enu) {
      in.gps_origin = g;
      enu.emplace(g);
    }
    std::string camera;
    if (cameras.size() == 1) {
      camera = cameras.front().name;
    } else {
      try {
        camera = CameraIdOfImage(name);
      } catch (const InputError& e) {
        r.Fail(std::string(e.what()) + " (with several cameras in " + intrinsics.string() +
               ", the camera id comes from CMU-style names)");
      }
    }
    in.images.push_back({name, camera, Pose(), enu->ToEnu(g)});
  }
  if (in.images.size() < 3) {
    throw InputError::InFile(gps_file.string(), "needs at least 3 GPS positions to align a model, got " +
                                                    std::to_string(in.images.size()));
  }
  CheckImages(in);
  return in;
}

MapBuildReport BuildMap(const MapInput& input, const MapBuildOptions& o,
                        const std::function<void(int, int, const std::string&)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  CheckImages(input);
  const fs::path logs = o.out / "logs", work = o.out / "colmap";
  std::error_code ec;
  fs::create_directories(logs, ec);
  fs::create_directories(work, ec);
  if (ec) throw InputError::InFile(o.out.string(), "cannot create map folder: " + ec.message());
  // One build per map folder: two would share COLMAP's database and logs.
  const OutputLock lock(logs / "build.lock", "map " + o.out.string());
  const fs::path db_path = work / "database.db";
  const fs::path sparse = work / "sparse";

  // Ids: cameras in key order, images in name order, fixed before COLMAP
  // sees them so that every later step agrees (REFERENCE §4).
  std::map<std::string, std::uint32_t> camera_ids;
  for (const auto& [key, cam] : input.cameras) camera_ids.emplace(key, static_cast<std::uint32_t>(camera_ids.size() + 1));
  std::vector<const MapInputImage*> sorted;
  for (const MapInputImage& im : input.images) sorted.push_back(&im);
  std::sort(sorted.begin(), sorted.end(), [](auto* a, auto* b) { return a->name < b->name; });

  // A map folder belongs to one input: resuming with other images, poses
  // or cameras would silently mix two maps.
  {
    std::ostringstream fp;
    for (const auto& [key, cam] : input.cameras) {
      fp << key << ' ' << CameraModelName(cam.model()) << ' ' << cam.width() << ' ' << cam.height();
      for (double p : cam.params()) fp << ' ' << FormatDouble(p);
      fp << '\n';
    }
    for (const MapInputImage* im : sorted) {
      const Eigen::Quaterniond& q = im->pose.Quaternion();
      fp << im->name << ' ' << im->camera << ' ' << FormatDouble(q.w()) << ' ' << FormatDouble(q.x()) << ' '
         << FormatDouble(q.y()) << ' ' << FormatDouble(q.z()) << ' ' << FormatDouble(im->pose.Translation().x())
         << ' ' << FormatDouble(im->pose.Translation().y()) << ' ' << FormatDouble(im->pose.Translation().z())
         << ' ' << FormatDouble(im->gps_enu.x()) << ' ' << FormatDouble(im->gps_enu.y()) << ' '
         << FormatDouble(im->gps_enu.z()) << '\n';
    }
    fp << input.image_dir.string() << '\n';
    const fs::path input_file = logs / "input.txt";
    if (fs::exists(input_file)) {
      std::ifstream in(input_file);
      std::stringstream previous;
      previous << in.rdbuf();
      if (previous.str() != fp.str()) {
        throw InputError::InFile(o.out.string(), "was built from other images, poses or cameras; "
                                                 "use a new map folder (or delete this one)");
      }
    } else {
      WriteFileAtomically(input_file, fp.str());
    }
  }

  MapBuildReport report;
  const std::string threads = std::to_string(o.threads);
  const std::vector<std::string>& kSteps = input.HasPoses() ? kPosedSteps : kGpsSteps;
  const fs::path model_dir = input.HasPoses() ? sparse : work / "aligned";
  // A step that runs invalidates the ones after it (a map built by an older
  // proca, without a step added since, re-runs from that step on).
  bool rerun_rest = false;
  for (std::size_t si = 0; si < kSteps.size(); ++si) {
    const std::string& step = kSteps[si];
    const fs::path marker = logs / (step + ".done");
    const fs::path log = logs / (step + ".log");
    // A marker holds the step's settings where they can change between runs
    // of one map folder; other settings re-run the step (and those after it).
    std::string settings = step + "\n";
    if (step == "gps_adjustment") {
      settings = step +
                 (o.gps_adjustment ? " sigma " + FormatDouble(o.gps_sigma_m) + " path " + FormatDouble(o.path_sigma_m) +
                                         (o.rig ? " rig" + (o.rig_from.empty() ? "" : " from " + o.rig_from.string()) : "") +
                                         (o.vehicle_start ? " vehicle" : "")
                                   : " off") +
                 "\n";
    }
    bool done = !rerun_rest && fs::exists(marker);
    if (done) {
      std::ifstream in(marker);
      std::stringstream held;
      held << in.rdbuf();
      done = held.str() == settings;
    }
    MapBuildStep record{step, 0, done};
    if (!record.skipped && !rerun_rest) {
      for (std::size_t later = si + 1; later < kSteps.size(); ++later) fs::remove(logs / (kSteps[later] + ".done"), ec);
      rerun_rest = true;
    }
    if (progress) progress(static_cast<int>(si) + 1, static_cast<int>(kSteps.size()), step);
    const auto ts = std::chrono::steady_clock::now();
    if (!record.skipped) {
      if (step == "database") {
        const fs::path partial = work / "database.db.partial";
        fs::remove(partial, ec);
        RunColmap("database_creator", {"--database_path", partial.string()}, log);
        {
          ColmapDatabase db = ColmapDatabase::Open(partial, false);
          db.Begin();
          for (const auto& [key, id] : camera_ids) db.AddCamera(id, input.cameras.at(key));
          for (std::size_t i = 0; i < sorted.size(); ++i) {
            db.AddImage(static_cast<std::uint32_t>(i + 1), sorted[i]->name, camera_ids.at(sorted[i]->camera),
                        input.HasPoses() ? sorted[i]->pose.Center() : sorted[i]->gps_enu);
          }
          db.Commit();
        }
        fs::rename(partial, db_path);
      } else if (step == "features") {
        // Images already in the database keep their ids and cameras; an
        // interrupted extraction resumes where it stopped.
        // Only the listed images: the folder may hold others (queries, say)
        // that COLMAP would otherwise add to the map with cameras of its own.
        std::string list;
        for (const MapInputImage* im : sorted) list += im->name + "\n";
        WriteFileAtomically(work / "image-list.txt", list);
        RunColmap("feature_extractor",
                  {"--database_path", db_path.string(), "--image_path", input.image_dir.string(), "--image_list_path",
                   (work / "image-list.txt").string(), "--SiftExtraction.use_gpu", "0",
                   "--SiftExtraction.num_threads", threads},
                  log);
        const ColmapDatabase db = ColmapDatabase::Open(db_path, true);
        for (const ColmapDbImage& im : db.Images()) {
          if (db.NumKeypoints(im.id) == 0) {
            throw InputError::InFile((input.image_dir / im.name).string(),
                                     "COLMAP found no features (unreadable or blank image?)");
          }
        }
      } else if (step == "sequential_matching") {
        RunColmap("sequential_matcher",
                  {"--database_path", db_path.string(), "--SiftMatching.use_gpu", "0", "--SiftMatching.num_threads",
                   threads, "--SequentialMatching.overlap", std::to_string(o.sequential_overlap)},
                  log);
      } else if (step == "spatial_matching") {
        RunColmap("spatial_matcher",
                  {"--database_path", db_path.string(), "--SiftMatching.use_gpu", "0", "--SiftMatching.num_threads",
                   threads, "--SpatialMatching.is_gps", "0", "--SpatialMatching.max_num_neighbors",
                   std::to_string(o.spatial_neighbors), "--SpatialMatching.max_distance",
                   std::to_string(o.spatial_max_distance_m)},
                  log);
      } else if (step == "triangulation") {
        ColmapModel poses;
        for (const auto& [key, id] : camera_ids) poses.cameras.emplace(id, input.cameras.at(key));
        for (std::size_t i = 0; i < sorted.size(); ++i) {
          ColmapImage im;
          im.id = static_cast<std::uint32_t>(i + 1);
          im.camera_id = camera_ids.at(sorted[i]->camera);
          im.name = sorted[i]->name;
          im.pose = sorted[i]->pose;
          poses.images.emplace(im.id, im);
        }
        WriteColmapModel(work / "poses", poses, ColmapModelFormat::kText);
        const fs::path partial = work / "sparse.partial";
        fs::remove_all(partial, ec);
        fs::create_directories(partial);
        RunColmap("point_triangulator",
                  {"--database_path", db_path.string(), "--image_path", input.image_dir.string(), "--input_path",
                   (work / "poses").string(), "--output_path", partial.string(), "--clear_points", "1",
                   "--Mapper.ba_refine_focal_length", "0", "--Mapper.ba_refine_principal_point", "0",
                   "--Mapper.ba_refine_extra_params", "0", "--Mapper.num_threads", threads},
                  log);
        fs::remove_all(sparse, ec);
        fs::rename(partial, sparse);
      } else if (step == "reconstruction") {
        const fs::path partial = work / "mapper.partial";
        fs::remove_all(partial, ec);
        fs::create_directories(partial);
        RunColmap("mapper",
                  {"--database_path", db_path.string(), "--image_path", input.image_dir.string(), "--output_path",
                   partial.string(), "--Mapper.ba_refine_focal_length", "0", "--Mapper.ba_refine_principal_point",
                   "0", "--Mapper.ba_refine_extra_params", "0", "--Mapper.num_threads",
                   std::to_string(o.mapper_threads > 0 ? o.mapper_threads : o.threads)},
                  log);
        fs::remove_all(work / "mapper", ec);
        fs::rename(partial, work / "mapper");
      } else if (step == "alignment") {
        // Every model of the mapper with enough images is aligned to the
        // GPS positions; they then share the ENU frame.
        std::ostringstream ref;
        for (const MapInputImage* im : sorted) {
          ref << im->name << ' ' << FormatDouble(im->gps_enu.x()) << ' ' << FormatDouble(im->gps_enu.y()) << ' '
              << FormatDouble(im->gps_enu.z()) << '\n';
        }
        WriteFileAtomically(work / "gps-enu.txt", ref.str());
        const fs::path partial = work / "aligned.partial";
        fs::remove_all(partial, ec);
        fs::create_directories(partial);
        std::vector<fs::path> mapped;
        for (const fs::directory_entry& e : fs::directory_iterator(work / "mapper")) {
          if (e.is_directory()) mapped.push_back(e.path());
        }
        std::sort(mapped.begin(), mapped.end());
        int aligned = 0;
        std::ofstream(log, std::ios::trunc).close();
        for (const fs::path& m : mapped) {
          if (ReadColmapModel(m).images.size() < 3) continue;
          const fs::path dst = partial / m.filename();
          fs::create_directories(dst);
          const fs::path one_log = logs / ("alignment-" + m.filename().string() + ".log");
          RunColmap("model_aligner",
                    {"--input_path", m.string(), "--output_path", dst.string(), "--ref_images_path",
                     (work / "gps-enu.txt").string(), "--ref_is_gps", "0", "--alignment_type", "custom",
                     "--robust_alignment", "1", "--robust_alignment_max_error",
                     std::to_string(o.alignment_max_error_m)},
                    one_log);
          if (fs::exists(dst / "images.bin")) {
            ++aligned;
          } else {
            fs::remove_all(dst, ec);  // too few GPS inliers: this part is left out
          }
        }
        if (aligned == 0) {
          throw InputError::InFile(logs.string(), mapped.empty()
                                                      ? "COLMAP's mapper reconstructed nothing (too few matches?)"
                                                      : "no reconstructed model could be aligned to the GPS positions");
        }
        fs::remove_all(model_dir, ec);
        fs::rename(partial, model_dir);
      } else if (step == "gps_adjustment") {
        // The aligned models into one GPS-adjusted model (gps_adjustment.h).
        const fs::path partial = work / "adjusted.partial";
        fs::remove_all(partial, ec);
        if (o.gps_adjustment) {
          std::vector<ColmapModel> models;
          std::vector<fs::path> dirs;
          for (const fs::directory_entry& e : fs::directory_iterator(model_dir)) {
            if (e.is_directory()) dirs.push_back(e.path());
          }
          std::sort(dirs.begin(), dirs.end());
          for (const fs::path& d : dirs) models.push_back(ReadColmapModel(d));
          std::map<std::string, Eigen::Vector3d> gps;
          for (const MapInputImage& im : input.images) gps.emplace(im.name, im.gps_enu);
          GpsAdjustmentOptions ga;
          ga.gps_sigma_m = o.gps_sigma_m;
          ga.threads = o.threads;
          ga.path_sigma_m = o.path_sigma_m;
          if (o.rig) ga.frame_of_image = CmuRigFrames(input.images);
          if (o.rig && !o.rig_from.empty()) ga.rig_calibration = RigFromMap(o.rig_from, models);
          if (o.vehicle_start) ga.two_view = ColmapDatabase::Open(db_path, true).TwoViewGeometries();
          GpsAdjustmentReport gr;
          const ColmapModel adjusted = AdjustModelsToGps(models, gps, ga, &gr);
          WriteColmapModel(partial, adjusted, ColmapModelFormat::kBinary);
          std::ostringstream msg;
          msg << "models " << gr.models << " (" << gr.models_left_out << " left out), images " << gr.images
              << ", rig links " << gr.rig_links << "; starts adjusted:";
          for (const auto& [name, median] : gr.final_median_by_start_m) msg << ' ' << name << ' ' << median << " m";
          msg << " from GPS; kept " << gr.start;
          if (gr.vehicle_started > 0) msg << " (" << gr.vehicle_started << " images from the two-view geometries)";
          msg << ", points " << gr.points_before << " -> " << gr.points_after << ", observations "
              << gr.observations_after << ", mean error " << gr.mean_error_px << " px; centres to GPS: median "
              << gr.start_median_m << " m at the start, " << gr.final_median_m << " m adjusted\n";
          WriteFileAtomically(log, msg.str());
        } else {
          fs::create_directories(partial);  // empty: the store takes the aligned models
          WriteFileAtomically(log, "off (--no-gps-adjustment)\n");
        }
        fs::remove_all(work / "adjusted", ec);
        fs::rename(partial, work / "adjusted");
      } else if (step == "store") {
        // One model when the poses are known; in GPS mode the adjusted model,
        // or every aligned model (the two cameras of a rig often reconstruct
        // separately) when the adjustment is off.
        std::vector<fs::path> models;
        if (input.HasPoses()) {
          models.push_back(model_dir);
        } else if (fs::exists(work / "adjusted" / "images.bin")) {
          models.push_back(work / "adjusted");
        } else {
          for (const fs::directory_entry& e : fs::directory_iterator(model_dir)) {
            if (e.is_directory()) models.push_back(e.path());
          }
          std::sort(models.begin(), models.end());
        }
        ReferenceMap map = MapFromModels(models, ColmapDatabase::Open(db_path, true), camera_ids);
        map.enu_origin = input.gps_origin;
        SaveReferenceMap(MapStorePath(o.out), map);
      }
      WriteFileAtomically(marker, settings);
    }
    record.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
    report.steps.push_back(record);
    if (step == o.stop_after) break;
  }
  report.complete = fs::exists(logs / "store.done");
  if (report.complete) {
    const ReferenceMap map = LoadReferenceMap(MapStorePath(o.out));
    report.stats = ComputeMapStats(map);
    report.registered_images = map.images.size();
    if (!input.HasPoses()) {
      std::unordered_map<std::string, Eigen::Vector3d> gps;
      for (const MapInputImage& im : input.images) gps.emplace(im.name, im.gps_enu);
      std::vector<double> d;
      for (const MapImage& im : map.images) d.push_back((im.pose.Center() - gps.at(im.name)).norm());
      if (!d.empty()) {
        std::sort(d.begin(), d.end());
        report.gps_median_m = d[d.size() / 2];
        report.gps_max_m = d.back();
      }
      std::ifstream in(logs / "gps_adjustment.log");
      std::getline(in, report.gps_adjustment);
    }
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace proca
