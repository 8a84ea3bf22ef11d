#include "mapping/map_builder.h"

#include <chrono>
#include <fstream>
#include <set>
#include <sstream>
#include <unordered_map>

#include "eval/cmu_dataset.h"
#include "eval/text_io.h"
#include "geometry/input_error.h"
#include "mapping/colmap_database.h"
#include "mapping/colmap_model.h"
#include "mapping/colmap_runner.h"

namespace fs = std::filesystem;

namespace proca {
namespace {

const std::vector<std::string> kSteps = {"database", "features", "sequential_matching", "spatial_matching",
                                         "triangulation", "store"};

void CheckImages(const MapInput& input) {
  if (input.images.empty()) throw InputError("no reference images to map");
  std::error_code ec;
  for (const MapInputImage& im : input.images) {
    const fs::path p = input.image_dir / im.name;
    if (!fs::is_regular_file(p, ec)) {
      throw InputError::InFile(p.string(), "image listed with a pose does not exist");
    }
    if (fs::file_size(p, ec) == 0) throw InputError::InFile(p.string(), "image file is empty");
    if (input.cameras.count(im.camera) == 0) {
      throw InputError("image " + im.name + " has no camera '" + im.camera + "'");
    }
  }
}

bool IsImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png";
}

}  // namespace

fs::path MapStorePath(const fs::path& map_dir) { return map_dir / "map.proca"; }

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

MapBuildReport BuildMap(const MapInput& input, const MapBuildOptions& o,
                        const std::function<void(int, int, const std::string&)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  CheckImages(input);
  const fs::path logs = o.out / "logs", work = o.out / "colmap";
  std::error_code ec;
  fs::create_directories(logs, ec);
  fs::create_directories(work, ec);
  if (ec) throw InputError::InFile(o.out.string(), "cannot create map folder: " + ec.message());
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
         << '\n';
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
  for (std::size_t si = 0; si < kSteps.size(); ++si) {
    const std::string& step = kSteps[si];
    const fs::path marker = logs / (step + ".done");
    const fs::path log = logs / (step + ".log");
    MapBuildStep record{step, 0, fs::exists(marker)};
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
                        sorted[i]->pose.Center());
          }
          db.Commit();
        }
        fs::rename(partial, db_path);
      } else if (step == "features") {
        // Images already in the database keep their ids and cameras; an
        // interrupted extraction resumes where it stopped.
        RunColmap("feature_extractor",
                  {"--database_path", db_path.string(), "--image_path", input.image_dir.string(),
                   "--SiftExtraction.use_gpu", "0", "--SiftExtraction.num_threads", threads},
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
      } else if (step == "store") {
        const ColmapModel model = ReadColmapModel(sparse);
        const ColmapDatabase db = ColmapDatabase::Open(db_path, true);
        ReferenceMap map;
        std::unordered_map<std::uint32_t, std::uint32_t> camera_index;
        for (const auto& [key, id] : camera_ids) {
          camera_index.emplace(id, static_cast<std::uint32_t>(map.cameras.size()));
          map.cameras.push_back({key, model.cameras.at(id)});
        }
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
          if (rows != mi.keypoints.size() || im.points2d.size() != mi.keypoints.size()) {
            throw InputError::InFile(db_path.string(), "keypoints of " + im.name + " disagree with the model");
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
        SaveReferenceMap(MapStorePath(o.out), map);
      }
      WriteFileAtomically(marker, step + "\n");
    }
    record.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
    report.steps.push_back(record);
    if (step == o.stop_after) break;
  }
  report.complete = fs::exists(logs / "store.done");
  if (report.complete) report.stats = ComputeMapStats(LoadReferenceMap(MapStorePath(o.out)));
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace proca
