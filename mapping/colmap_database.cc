#include "mapping/colmap_database.h"

#include <sqlite3.h>

#include <cstring>

#include "core/input_error.h"

namespace proca {
namespace {

// A prepared statement that finalizes itself.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql, const std::string& path) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) {
      throw InputError::InFile(path, std::string("not a COLMAP database: ") + sqlite3_errmsg(db));
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  sqlite3_stmt* get() const { return stmt_; }

 private:
  sqlite3_stmt* stmt_ = nullptr;
};

}  // namespace

ColmapDatabase ColmapDatabase::Open(const std::filesystem::path& path, bool read_only) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError::InFile(path.string(), "COLMAP database does not exist");
  }
  sqlite3* db = nullptr;
  const int flags = read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
  if (sqlite3_open_v2(path.c_str(), &db, flags, nullptr) != SQLITE_OK) {
    const std::string msg = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    throw InputError::InFile(path.string(), "cannot open COLMAP database: " + msg);
  }
  ColmapDatabase out(db, path.string());
  out.Exec("SELECT count(*) FROM images");  // fails early for other files
  return out;
}

ColmapDatabase::~ColmapDatabase() {
  if (db_ != nullptr) sqlite3_close(db_);
}
ColmapDatabase::ColmapDatabase(ColmapDatabase&& other) noexcept : db_(other.db_), path_(std::move(other.path_)) {
  other.db_ = nullptr;
}
ColmapDatabase& ColmapDatabase::operator=(ColmapDatabase&& other) noexcept {
  std::swap(db_, other.db_);
  std::swap(path_, other.path_);
  return *this;
}

void ColmapDatabase::Fail(const std::string& what) const {
  throw InputError::InFile(path_, what + ": " + sqlite3_errmsg(db_));
}

void ColmapDatabase::Exec(const std::string& sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw InputError::InFile(path_, "COLMAP database query failed: " + msg);
  }
}

void ColmapDatabase::Begin() { Exec("BEGIN TRANSACTION"); }
void ColmapDatabase::Commit() { Exec("COMMIT"); }

void ColmapDatabase::AddCamera(std::uint32_t id, const Camera& camera) {
  Statement st(db_,
               "INSERT INTO cameras (camera_id, model, width, height, params, prior_focal_length) "
               "VALUES (?, ?, ?, ?, ?, 1)",
               path_);
  sqlite3_bind_int64(st.get(), 1, id);
  sqlite3_bind_int64(st.get(), 2, static_cast<int>(camera.model()));
  sqlite3_bind_int64(st.get(), 3, camera.width());
  sqlite3_bind_int64(st.get(), 4, camera.height());
  sqlite3_bind_blob(st.get(), 5, camera.params().data(),
                    static_cast<int>(camera.params().size() * sizeof(double)), SQLITE_TRANSIENT);
  if (sqlite3_step(st.get()) != SQLITE_DONE) Fail("cannot add camera " + std::to_string(id));
}

void ColmapDatabase::AddImage(std::uint32_t id, const std::string& name, std::uint32_t camera_id,
                              const std::optional<Eigen::Vector3d>& prior_center) {
  Statement st(db_,
               "INSERT INTO images (image_id, name, camera_id, prior_qw, prior_qx, prior_qy, prior_qz, "
               "prior_tx, prior_ty, prior_tz) VALUES (?, ?, ?, NULL, NULL, NULL, NULL, ?, ?, ?)",
               path_);
  sqlite3_bind_int64(st.get(), 1, id);
  sqlite3_bind_text(st.get(), 2, name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int64(st.get(), 3, camera_id);
  for (int k = 0; k < 3; ++k) {
    if (prior_center) {
      sqlite3_bind_double(st.get(), 4 + k, (*prior_center)[k]);
    } else {
      sqlite3_bind_null(st.get(), 4 + k);
    }
  }
  if (sqlite3_step(st.get()) != SQLITE_DONE) Fail("cannot add image " + name);
}

void ColmapDatabase::DeleteImage(std::uint32_t id) {
  const std::string i = std::to_string(id);
  Exec("DELETE FROM keypoints WHERE image_id = " + i);
  Exec("DELETE FROM descriptors WHERE image_id = " + i);
  // Pair ids hold both image ids (docs/colmap.md): ColmapPairId.
  const std::string base = std::to_string(kColmapPairIdBase);
  const std::string pairs = "pair_id % " + base + " = " + i + " OR pair_id / " + base + " = " + i;
  Exec("DELETE FROM matches WHERE " + pairs);
  Exec("DELETE FROM two_view_geometries WHERE " + pairs);
  Exec("DELETE FROM images WHERE image_id = " + i);
}

std::vector<ColmapDbImage> ColmapDatabase::Images() const {
  Statement st(db_, "SELECT image_id, name, camera_id FROM images ORDER BY image_id", path_);
  std::vector<ColmapDbImage> out;
  while (sqlite3_step(st.get()) == SQLITE_ROW) {
    out.push_back({static_cast<std::uint32_t>(sqlite3_column_int64(st.get(), 0)),
                   reinterpret_cast<const char*>(sqlite3_column_text(st.get(), 1)),
                   static_cast<std::uint32_t>(sqlite3_column_int64(st.get(), 2))});
  }
  return out;
}

std::size_t ColmapDatabase::NumCameras() const {
  Statement st(db_, "SELECT count(*) FROM cameras", path_);
  return sqlite3_step(st.get()) == SQLITE_ROW ? static_cast<std::size_t>(sqlite3_column_int64(st.get(), 0)) : 0;
}

std::size_t ColmapDatabase::NumKeypoints(std::uint32_t image_id) const {
  Statement st(db_, "SELECT rows FROM keypoints WHERE image_id = ?", path_);
  sqlite3_bind_int64(st.get(), 1, image_id);
  return sqlite3_step(st.get()) == SQLITE_ROW ? static_cast<std::size_t>(sqlite3_column_int64(st.get(), 0)) : 0;
}

std::vector<Eigen::Vector2f> ColmapDatabase::Keypoints(std::uint32_t image_id) const {
  Statement st(db_, "SELECT rows, cols, data FROM keypoints WHERE image_id = ?", path_);
  sqlite3_bind_int64(st.get(), 1, image_id);
  std::vector<Eigen::Vector2f> out;
  if (sqlite3_step(st.get()) != SQLITE_ROW) return out;
  const auto rows = static_cast<std::size_t>(sqlite3_column_int64(st.get(), 0));
  const auto cols = static_cast<std::size_t>(sqlite3_column_int64(st.get(), 1));
  const auto* data = static_cast<const float*>(sqlite3_column_blob(st.get(), 2));
  const auto bytes = static_cast<std::size_t>(sqlite3_column_bytes(st.get(), 2));
  if ((cols != 2 && cols != 4 && cols != 6) || bytes != rows * cols * sizeof(float)) {
    throw InputError::InFile(path_, "keypoints of image " + std::to_string(image_id) + " are malformed");
  }
  out.resize(rows);
  for (std::size_t r = 0; r < rows; ++r) out[r] = Eigen::Vector2f(data[r * cols], data[r * cols + 1]);
  return out;
}

std::vector<std::uint8_t> ColmapDatabase::Descriptors(std::uint32_t image_id, std::size_t* rows) const {
  Statement st(db_, "SELECT rows, cols, data FROM descriptors WHERE image_id = ?", path_);
  sqlite3_bind_int64(st.get(), 1, image_id);
  *rows = 0;
  if (sqlite3_step(st.get()) != SQLITE_ROW) return {};
  const auto n = static_cast<std::size_t>(sqlite3_column_int64(st.get(), 0));
  const auto cols = static_cast<std::size_t>(sqlite3_column_int64(st.get(), 1));
  const auto bytes = static_cast<std::size_t>(sqlite3_column_bytes(st.get(), 2));
  if (cols != 128 || bytes != n * 128) {
    throw InputError::InFile(path_, "descriptors of image " + std::to_string(image_id) + " are malformed");
  }
  const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(st.get(), 2));
  *rows = n;
  return std::vector<std::uint8_t>(data, data + bytes);
}

std::vector<TwoViewGeometry> ColmapDatabase::TwoViewGeometries() const {
  Statement st(db_, "SELECT pair_id, rows, cols, data, config, E FROM two_view_geometries WHERE rows > 0 ORDER BY pair_id",
               path_);
  std::vector<TwoViewGeometry> out;
  while (sqlite3_step(st.get()) == SQLITE_ROW) {
    const auto pair_id = static_cast<std::uint64_t>(sqlite3_column_int64(st.get(), 0));
    const auto rows = static_cast<std::size_t>(sqlite3_column_int64(st.get(), 1));
    const auto cols = sqlite3_column_int64(st.get(), 2);
    const auto bytes = static_cast<std::size_t>(sqlite3_column_bytes(st.get(), 3));
    TwoViewGeometry g;
    g.image_id1 = static_cast<std::uint32_t>(pair_id / kColmapPairIdBase);
    g.image_id2 = static_cast<std::uint32_t>(pair_id % kColmapPairIdBase);
    if (cols != 2 || bytes != rows * 2 * sizeof(std::uint32_t)) {
      throw InputError::InFile(path_, "two-view geometry of images " + std::to_string(g.image_id1) + " and " +
                                          std::to_string(g.image_id2) + " is malformed");
    }
    const auto* data = static_cast<const std::uint32_t*>(sqlite3_column_blob(st.get(), 3));
    g.matches.reserve(rows);
    for (std::size_t r = 0; r < rows; ++r) g.matches.emplace_back(data[2 * r], data[2 * r + 1]);
    g.config = sqlite3_column_int(st.get(), 4);
    // E: nine doubles, row by row (checked against the epipolar residuals of
    // COLMAP 3.8's own inliers: the transpose is five times worse).
    if (sqlite3_column_bytes(st.get(), 5) == 9 * static_cast<int>(sizeof(double))) {
      const auto* e = static_cast<const double*>(sqlite3_column_blob(st.get(), 5));
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) g.essential(r, c) = e[3 * r + c];
      }
    }
    out.push_back(std::move(g));
  }
  return out;
}

}  // namespace proca
