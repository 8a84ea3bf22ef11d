// proca map: build a reference map, or print a map's statistics.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "core/input_error.h"
#include "core/text_io.h"
#include "dataset/synth/scene_mesh.h"
#include "geometry/geodetic.h"
#include "mapping/map_builder.h"
#include "mapping/point_cloud.h"
#include "pipeline/cli.h"
#include "pipeline/commands.h"
#include "pipeline/option_checks.h"
#include "pipeline/path_options.h"

namespace proca {
namespace {

struct MapCommandOptions {
  std::filesystem::path dataset, images, model, gps, intrinsics, out, stats, mesh, export_ply, truth_gps;
  double voxel_m = 0;
  bool clean = false;
  bool provided_model = false;  // --dataset's slice's own sparse/ and database<N>.db
  OutlierRemoval removal;
  int slice = -1;
  std::vector<double> origin;  // --origin LAT LON ALT
  MapBuildOptions build;
};

void PrintStats(std::ostream& out, const MapStats& s) {
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "images %zu, points %zu, observations %zu (%.1f per image), mean track length %.2f, mean "
                "reprojection error %.3f px\n",
                s.images, s.points, s.observations, s.observations_per_image, s.mean_track_length,
                s.mean_reprojection_error_px);
  out << buf;
  if (!s.images_without_points.empty()) {
    out << s.images_without_points.size() << " reference image(s) see no 3D point (kept, not localizable against):";
    for (const std::string& name : s.images_without_points) out << ' ' << name;
    out << '\n';
  }
}

// How far a GPS map's camera centres are from reference positions of the
// same images (`name latitude longitude altitude`, e.g. RTK, or synth's
// gps-noiseless.txt), in the map's ENU frame. Names match by file name.
void PrintCentreDistances(std::ostream& out, const ReferenceMap& map, const std::filesystem::path& file) {
  if (!map.enu_origin) throw InputError::InFile(file.string(), "--truth-gps needs a GPS map (this one has no ENU origin)");
  const LocalEnuFrame frame(*map.enu_origin);
  std::map<std::string, Eigen::Vector3d> truth;
  TextRecordReader r(file);
  while (r.Next()) {
    r.ExpectFields(4, "name latitude longitude altitude");
    truth[std::filesystem::path(std::string(r.Field(0))).filename().string()] =
        frame.ToEnu({r.Double(1, "latitude"), r.Double(2, "longitude"), r.Metres(3, "altitude")});
  }
  std::vector<double> d;
  for (const MapImage& im : map.images) {
    const auto it = truth.find(std::filesystem::path(im.name).filename().string());
    if (it != truth.end()) d.push_back((im.pose.Center() - it->second).norm());
  }
  if (d.empty()) throw InputError::InFile(file.string(), "names none of the map's images");
  std::sort(d.begin(), d.end());
  char buf[200];
  std::snprintf(buf, sizeof(buf), "camera centres to %s (%zu images): median %.3f m, 90%% %.3f m, max %.3f m\n",
                file.filename().string().c_str(), d.size(), d[d.size() / 2], d[d.size() * 9 / 10], d.back());
  out << buf;
}

// The images and their cameras and poses (or GPS) that the options name.
MapInput ReadMapInput(const MapCommandOptions& options) {
  if (!options.gps.empty()) {
    if (options.images.empty() || options.intrinsics.empty()) {
      throw InputError("--gps needs --images DIR and --intrinsics FILE");
    }
    return MapInputFromGps(options.images, options.gps, options.intrinsics);
  }
  if (!options.dataset.empty()) {
    if (options.slice < 0) throw InputError("--dataset needs --slice N");
    return MapInputFromCmuSlice(options.dataset, options.slice);
  }
  if (options.images.empty() || options.model.empty()) {
    throw InputError(
        "give --dataset DIR --slice N, --images DIR --model POSES, or --images DIR --gps FILE --intrinsics FILE "
        "(or --stats MAP)");
  }
  // A file ending .nvm is VisualSfM's model; anything else a COLMAP model folder.
  if (options.model.extension() == ".nvm") return MapInputFromNvm(options.images, options.model, options.intrinsics);
  return MapInputFromColmapModel(options.images, options.model);
}

int Run(const MapCommandOptions& options, const CommandIo& io) {
  if (!options.stats.empty()) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::filesystem::path store =
        std::filesystem::is_directory(options.stats) ? MapStorePath(options.stats) : options.stats;
    const ReferenceMap map = LoadReferenceMap(store);
    const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    io.out << store.string() << ": ";
    PrintStats(io.out, ComputeMapStats(map));
    std::vector<std::size_t> kept;
    if (options.clean) {
      kept = InlierPoints(map, options.removal);
      io.out << "clean: kept " << kept.size() << " of " << map.points.size() << " points (mean distance to "
             << options.removal.neighbours << " neighbours within " << options.removal.std_multiplier
             << " standard deviations)\n";
    }
    if (!options.export_ply.empty()) {
      PointCloudExport ply;
      ply.voxel_m = options.voxel_m;
      if (options.clean) ply.clean = options.removal;
      const std::size_t n = ExportPointCloudPly(map, options.export_ply, ply);
      io.out << "wrote " << n << " points to " << options.export_ply.string() << '\n';
    }
    if (!options.mesh.empty()) {
      // How far the 3D points are from the true surfaces (synthetic maps;
      // distances capped at 1 m); with --clean, of the points kept too.
      const synth::TriangleMesh mesh = synth::ReadScenePly(options.mesh);
      const synth::MeshDistance distance(mesh);  // holds a reference to mesh
      const auto print = [&](const char* what, const std::vector<Eigen::Vector3d>& xyz) {
        const std::vector<double> d = distance.SortedDistances(xyz);
        if (d.empty()) return;
        char buf[240];
        std::snprintf(buf, sizeof(buf),
                      "point-to-mesh distance%s: median %.4f m, 25%% %.4f m, 75%% %.4f m, 90%% %.4f m, 99%% %.4f m\n",
                      what, d[d.size() / 2], d[d.size() / 4], d[d.size() * 3 / 4], d[d.size() * 9 / 10],
                      d[d.size() * 99 / 100]);
        io.out << buf;
      };
      std::vector<Eigen::Vector3d> all, clean;
      for (const MapPoint& p : map.points) all.push_back(p.xyz);
      for (std::size_t i : kept) clean.push_back(map.points[i].xyz);
      print("", all);
      if (options.clean) print(" (kept points)", clean);
    }
    if (!options.truth_gps.empty()) PrintCentreDistances(io.out, map, options.truth_gps);
    spdlog::info("map: loaded in {:.3f} s", load_s);
    return kExitOk;
  }
  if (options.out.empty()) throw InputError("--out MAP is required to build a map");
  const MapInput input = ReadMapInput(options);
  MapBuildOptions build = options.build;
  build.out = options.out;
  if (options.provided_model) {
    if (options.dataset.empty()) throw InputError("--provided-model needs --dataset DIR --slice N");
    const std::filesystem::path slice = options.dataset / ("slice" + std::to_string(options.slice));
    build.provided_model = slice / "sparse";
    build.provided_database = slice / ("database" + std::to_string(options.slice) + ".db");
    spdlog::info("map: the slice's own model {} and database {}, no COLMAP step", build.provided_model.string(),
                 build.provided_database.string());
  }
  if (!options.origin.empty()) {
    build.enu_origin = GeodeticPoint{options.origin[0], options.origin[1], options.origin[2]};
    try {
      const LocalEnuFrame checked(*build.enu_origin);  // refused here, before COLMAP runs
    } catch (const InputError& e) {
      throw InputError(std::string("--origin: ") + e.what());
    }
  }
  spdlog::info("map: {} reference images, {} cameras, into {}", input.images.size(), input.cameras.size(),
               options.out.string());
  const MapBuildReport r = BuildMap(input, build, [&](int i, int n, const std::string& step) {
    io.err << "map [" << i << "/" << n << "] " << step << "\n" << std::flush;
  });
  nlohmann::json steps = nlohmann::json::array();
  for (const MapBuildStep& s : r.steps) {
    steps.push_back({{"step", s.name}, {"seconds", s.seconds}, {"resumed", s.skipped}});
    io.err << "map: " << s.name << (s.skipped ? " (done earlier)" : "") << " " << static_cast<int>(s.seconds * 10) / 10.0
           << " s\n";
  }
  const nlohmann::json report = {
      {"images", r.stats.images},
      {"points", r.stats.points},
      {"observations", r.stats.observations},
      {"mean_track_length", r.stats.mean_track_length},
      {"mean_reprojection_error_px", r.stats.mean_reprojection_error_px},
      {"seconds", r.seconds},
      {"seconds_per_image", input.images.empty() ? 0.0 : r.seconds / input.images.size()},
      {"registered_images", r.registered_images},
      {"images_without_points", r.stats.images_without_points},
      {"input_images", input.images.size()},
      {"steps", steps}};
  nlohmann::json full = report;
  if (!input.HasPoses()) {
    full["gps_origin"] = {input.gps_origin->latitude_deg, input.gps_origin->longitude_deg, input.gps_origin->altitude_m};
    full["gps_median_distance_m"] = r.gps_median_m;
    full["gps_max_distance_m"] = r.gps_max_m;
    full["gps_adjustment"] = r.gps_adjustment;
    if (!r.gps_adjustment.empty()) io.err << "map: gps_adjustment: " << r.gps_adjustment << "\n";
    char buf[200];
    std::snprintf(buf, sizeof(buf), "map: %zu of %zu images registered; aligned centres to GPS: median %.2f m, max %.2f m\n",
                  r.registered_images, input.images.size(), r.gps_median_m, r.gps_max_m);
    io.err << buf;
  }
  WriteFileAtomically(options.out / "report.json", full.dump(2) + "\n");
  io.out << MapStorePath(options.out).string() << ": ";
  PrintStats(io.out, r.stats);
  return kExitOk;
}

}  // namespace

void AddMapCommand(CLI::App& app, CommandAction* run) {
  auto options = std::make_shared<MapCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "map", "Build a geo-tagged reference map (COLMAP triangulation from known poses), or show its stats");
  Reads(cmd->add_option("--dataset", options->dataset, "Extended CMU-Seasons folder (with --slice)"));
  cmd->add_option("--slice", options->slice, "Slice number in the dataset");
  Reads(cmd->add_option("--images", options->images, "Folder of reference images (with --model)"));
  Reads(cmd->add_option("--model", options->model,
                  "Reference poses: a COLMAP model folder (cameras, images) or an NVM_V3 file (VisualSfM's; the "
                  "original CMU-Seasons' 3D-models/sliceN.nvm)"));
  Reads(cmd->add_option("--gps", options->gps, "GPS-only mode: 'name latitude longitude altitude' per image (with --images)"));
  Reads(cmd->add_option("--intrinsics", options->intrinsics,
                  "GPS-only mode and NVM models: cameras as 'key MODEL W H params'"));
  cmd->add_option("--alignment-max-error", options->build.alignment_max_error_m,
                  "GPS-only mode: RANSAC threshold (m) for aligning to GPS")->check(Above(0))
      ->capture_default_str();
  cmd->add_option("--gps-sigma", options->build.adjustment.gps_sigma_m,
                  "GPS-only mode: GPS noise (m per axis) weighting the centre priors of the bundle adjustment")
      ->capture_default_str()
      ->check(Above(0));
  cmd->add_option("--path-sigma", options->build.adjustment.path_sigma_m,
                  "GPS-only mode: smooth-path prior of the adjustment, sigma (m) of a camera's second differences "
                  "of consecutive centres (0: off)")
      ->capture_default_str()
      ->check(AtLeast(0));
  cmd->add_flag("--rig", options->build.rig,
                "GPS-only mode: tie the cameras of one CMU-Seasons frame (img_<index>_c<k>_<ts>us) into a rigid "
                "rig in the adjustment");
  ReadsMap(cmd->add_option("--rig-from", options->build.rig_from,
                  "GPS-only mode, with --rig: take the rig's relative poses from this map (same vehicle) and hold "
                  "them fixed"));
  cmd->add_flag("!--no-vehicle-start", options->build.vehicle_start,
                "GPS-only mode: adjust only from the mapper's poses, not also from rotations of the two-view "
                "geometries and the GPS heading");
  cmd->add_flag("!--no-gps-adjustment", options->build.gps_adjustment,
                "GPS-only mode: keep model_aligner's similarity alignment, no bundle adjustment with GPS priors");
  Writes(cmd->add_option("--out", options->out, "Map folder (re-running resumes at the first unfinished step)"));
  cmd->add_option("--origin", options->origin,
                  "Known-pose maps: the WGS84 latitude, longitude (deg) and ellipsoidal height (m) of the world "
                  "frame's origin, whose x, y, z are east, north, up; recorded in the map so localized poses get "
                  "their place on the globe")
      ->expected(3);
  cmd->add_flag("--provided-model", options->provided_model,
                "With --dataset: the slice's own COLMAP model (sparse/, binary or text) and database<N>.db as the "
                "map, as CMU-Seasons distributes them, instead of triangulating");
  ReadsMap(cmd->add_option("--stats", options->stats, "Print the statistics of an existing map and exit"));
  Writes(cmd->add_option("--export-ply", options->export_ply, "With --stats: write the coloured 3D points as PLY"));
  cmd->add_option("--voxel", options->voxel_m, "With --export-ply: one point per voxel of this size (m)")
      ->check(AtLeast(0.0));
  cmd->add_flag("--clean", options->clean,
                "With --stats: remove statistical outliers (PCL) from the exported points and the mesh distances");
  cmd->add_option("--clean-neighbours", options->removal.neighbours,
                  "With --clean: neighbours whose mean distance is compared")
      ->capture_default_str()
      ->check(AtLeast(1));
  cmd->add_option("--clean-std", options->removal.std_multiplier,
                  "With --clean: keep points within the mean plus this many standard deviations")
      ->capture_default_str()
      ->check(Above(0));
  Reads(cmd->add_option("--truth-gps", options->truth_gps,
                  "With --stats: reference positions 'name latitude longitude altitude' to measure a GPS map's centres against"));
  Reads(cmd->add_option("--mesh", options->mesh,
                  "With --stats: the true scene mesh (synth's scene.ply) to measure the points against"));
  cmd->add_option("--sequential-overlap", options->build.sequential_overlap, "Sequential matching overlap")
      ->capture_default_str()
      ->check(AtLeast(1));
  cmd->add_option("--spatial-neighbors", options->build.spatial_neighbors, "Spatial matching neighbours")
      ->capture_default_str()
      ->check(AtLeast(1));
  cmd->add_option("--threads", options->build.threads, "COLMAP threads")->capture_default_str()->check(AtLeast(1));
  cmd->callback([run, options] { *run = [options](const CommandIo& io) { return Run(*options, io); }; });
}

}  // namespace proca
