#include "eval/colmap_registration.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <set>

#include "core/input_error.h"
#include "core/text_io.h"
#include "mapping/colmap_database.h"
#include "mapping/colmap_model.h"
#include "mapping/colmap_runner.h"

namespace proca {

namespace fs = std::filesystem;

namespace {

// The queries into the database (a copy of the map's), a camera per
// distinct intrinsics after the map's; returns their names, one per line.
std::string AddQueries(const fs::path& db_path, const std::vector<ColmapQuery>& queries) {
  ColmapDatabase db = ColmapDatabase::Open(db_path, false);
  std::set<std::string> names;
  std::uint32_t next_image = 1;
  for (const ColmapDbImage& im : db.Images()) {
    names.insert(im.name);
    next_image = std::max(next_image, im.id + 1);
  }
  std::uint32_t next_camera = static_cast<std::uint32_t>(db.NumCameras()) + 1;
  std::vector<std::pair<Camera, std::uint32_t>> cameras;
  std::string list;
  db.Begin();
  for (const ColmapQuery& q : queries) {
    if (!names.insert(q.name).second) {
      throw InputError("query " + q.name + " has the name of a reference image (or is listed twice)");
    }
    std::uint32_t camera_id = 0;
    for (const auto& [cam, id] : cameras) {
      if (cam == q.camera) camera_id = id;
    }
    if (camera_id == 0) {
      camera_id = next_camera++;
      db.AddCamera(camera_id, q.camera);
      cameras.emplace_back(q.camera, camera_id);
    }
    db.AddImage(next_image++, q.name, camera_id, std::nullopt);
    list += q.name + "\n";
  }
  db.Commit();
  return list;
}

// COLMAP's vocabulary-tree matcher aborts on an image without features
// (one it could not read, say): such queries leave the database and stay
// unregistered, which the benchmark counts as failures. Returns the names
// of the others, one per line.
std::string DropQueriesWithoutFeatures(const fs::path& db_path, const std::vector<ColmapQuery>& queries) {
  ColmapDatabase db = ColmapDatabase::Open(db_path, false);
  std::set<std::string> wanted;
  for (const ColmapQuery& q : queries) wanted.insert(q.name);
  std::string list;
  db.Begin();
  for (const ColmapDbImage& im : db.Images()) {
    if (!wanted.count(im.name)) continue;
    if (db.NumKeypoints(im.id) > 0) {
      list += im.name + "\n";
    } else {
      db.DeleteImage(im.id);
    }
  }
  db.Commit();
  return list;
}

}  // namespace

ColmapRegistrationResult RegisterWithColmap(const fs::path& map_dir, const fs::path& query_images,
                                            const std::vector<ColmapQuery>& queries,
                                            const ColmapRegistrationOptions& options,
                                            const std::function<void(const std::string&)>& progress) {
  const fs::path map_db = map_dir / "colmap" / "database.db", model = map_dir / "colmap" / "sparse";
  if (!fs::exists(map_db) || !fs::exists(model / "images.bin")) {
    throw InputError::InFile(map_dir.string(), "has no COLMAP database and model from known poses "
                                               "(colmap/database.db, colmap/sparse/): build it with proca map");
  }
  if (queries.empty()) throw InputError("no queries to register");
  const fs::path logs = options.work / "logs";
  fs::create_directories(logs);
  const std::string threads = std::to_string(options.threads);
  ColmapRegistrationResult result;
  auto step = [&](const std::string& name, const std::function<void()>& run) {
    if (progress) progress(name);
    const auto t0 = std::chrono::steady_clock::now();
    run();
    result.step_seconds.emplace_back(name, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  };

  // vocab_tree_builder aborts when asked for more images than the database holds.
  int vocabulary_images = options.vocabulary_images;
  if (vocabulary_images > 0 &&
      static_cast<std::size_t>(vocabulary_images) >= ColmapDatabase::Open(map_db, true).Images().size()) {
    vocabulary_images = -1;
  }
  const fs::path tree = options.work / "vocab-tree.bin";
  step("vocabulary_tree", [&] {
    RunColmap("vocab_tree_builder",
              {"--database_path", map_db.string(), "--vocab_tree_path", tree.string(), "--num_visual_words",
               std::to_string(options.visual_words), "--max_num_images", std::to_string(vocabulary_images)},
              logs / "vocabulary_tree.log");
  });
  result.vocabulary_seconds = result.step_seconds.back().second;

  // The queries go into a copy of the map's database, with their own cameras.
  const fs::path db_path = options.work / "database.db";
  step("database", [&] {
    fs::copy_file(map_db, db_path, fs::copy_options::overwrite_existing);
    WriteFileAtomically(options.work / "queries.txt", AddQueries(db_path, queries));
  });
  const auto t_queries = std::chrono::steady_clock::now();
  step("query_features", [&] {
    RunColmap("feature_extractor",
              {"--database_path", db_path.string(), "--image_path", query_images.string(), "--image_list_path",
               (options.work / "queries.txt").string(), "--SiftExtraction.use_gpu", "0", "--SiftExtraction.num_threads",
               threads},
              logs / "query_features.log");
  });
  const std::string matched = DropQueriesWithoutFeatures(db_path, queries);
  WriteFileAtomically(options.work / "matched-queries.txt", matched);
  if (matched.empty()) {
    result.query_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_queries).count();
    return result;
  }
  step("vocabulary_tree_matching", [&] {
    RunColmap("vocab_tree_matcher",
              {"--database_path", db_path.string(), "--VocabTreeMatching.vocab_tree_path", tree.string(),
               "--VocabTreeMatching.match_list_path", (options.work / "matched-queries.txt").string(),
               "--VocabTreeMatching.num_images", std::to_string(options.retrieved_images), "--SiftMatching.use_gpu",
               "0", "--SiftMatching.num_threads", threads},
              logs / "vocabulary_tree_matching.log");
  });
  const fs::path registered = options.work / "registered";
  step("registration", [&] {
    fs::remove_all(registered);
    fs::create_directories(registered);
    RunColmap("image_registrator",
              {"--database_path", db_path.string(), "--input_path", model.string(), "--output_path",
               registered.string(), "--Mapper.ba_refine_focal_length", "0", "--Mapper.ba_refine_principal_point", "0",
               "--Mapper.ba_refine_extra_params", "0", "--Mapper.num_threads", threads},
              logs / "registration.log");
  });
  result.query_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_queries).count();
  const ColmapModel out = ReadColmapModel(registered);
  std::map<std::string, Pose> by_name;
  for (const auto& [id, im] : out.images) by_name.emplace(im.name, im.pose);
  for (const ColmapQuery& q : queries) {
    const auto it = by_name.find(q.name);
    if (it != by_name.end()) result.poses.push_back({q.name, it->second});
  }
  return result;
}

}  // namespace proca
