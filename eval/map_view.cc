#include "eval/map_view.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <unordered_map>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

#include "core/input_error.h"
#include "core/text_io.h"
#include "eval/map_view_page.h"
#include "geometry/pose_error.h"

namespace proca {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr int kCameraFloats = 14;  // centre, camera-to-view rotation (column-major), tan of the half angles

struct ClassStyle {
  const char* label;
  const char* colour;
};
// Indexed by ViewErrorClass.
constexpr ClassStyle kClassStyles[] = {
    {"within 0.25 m, 2°", "#2ecc71"}, {"within 0.5 m, 5°", "#f1c40f"}, {"within 5 m, 10°", "#e67e22"},
    {"beyond 5 m, 10°", "#e74c3c"},   {"fallback (not refined)", "#b06ad9"}, {"no ground truth", "#5dade2"},
};

// The view's frame: `up` (the reference cameras' mean up) along +y, as
// three.js draws it, and the cameras' mean centre at the origin.
struct ViewFrame {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3f Point(const Eigen::Vector3d& world) const { return (rotation * (world - origin)).cast<float>(); }
};

ViewFrame FrameOf(const std::vector<ViewMap>& maps) {
  Eigen::Vector3d down = Eigen::Vector3d::Zero(), centre = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (const ViewMap& m : maps) {
    for (const MapImage& im : m.map->images) {
      // Image y points down: the camera's y axis in the world is down for a
      // level camera.
      down += im.pose.Rotation().transpose().col(1);
      centre += im.pose.Center();
      ++n;
    }
  }
  ViewFrame f;
  f.origin = centre / static_cast<double>(n);
  if (down.norm() > 1e-9) {
    f.rotation = Eigen::Quaterniond::FromTwoVectors(-down.normalized(), Eigen::Vector3d::UnitY()).toRotationMatrix();
  }
  return f;
}

void AppendCamera(const ViewFrame& frame, const Pose& pose, const Camera& camera, std::vector<float>* out) {
  const Eigen::Vector3f c = frame.Point(pose.Center());
  const Eigen::Matrix3d to_view = frame.rotation * pose.Rotation().transpose();
  out->insert(out->end(), {c.x(), c.y(), c.z()});
  for (int col = 0; col < 3; ++col) {
    for (int row = 0; row < 3; ++row) out->push_back(static_cast<float>(to_view(row, col)));
  }
  out->push_back(static_cast<float>(0.5 * camera.width() / camera.FocalX()));
  out->push_back(static_cast<float>(0.5 * camera.height() / camera.FocalY()));
}

// The first point of each voxel, or nothing when more than `budget` voxels
// are occupied.
std::vector<std::size_t> FirstPerVoxel(const std::vector<MapPoint>& points, const Eigen::Vector3d& lo, double voxel,
                                       std::size_t budget) {
  std::unordered_map<std::uint64_t, std::size_t> first;
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d v = ((points[i].xyz - lo) / voxel).array().floor();
    const std::uint64_t key = (static_cast<std::uint64_t>(v.x()) << 42) | (static_cast<std::uint64_t>(v.y()) << 21) |
                              static_cast<std::uint64_t>(v.z());
    if (first.emplace(key, i).second) {
      kept.push_back(i);
      if (kept.size() > budget) return {};
    }
  }
  return kept;
}

// One point per voxel, for the smallest voxel (searched by bisection of
// its logarithm) that keeps at most `budget` points; all of them when they
// fit. The points' spread, not their bounding box, sets the size: a
// route's points fill a thin band of their box.
std::vector<std::size_t> VoxelSubsample(const std::vector<MapPoint>& points, std::size_t budget) {
  std::vector<std::size_t> all(points.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  if (points.size() <= budget) return all;
  if (budget == 0) return {};
  Eigen::Vector3d lo = points[0].xyz, hi = points[0].xyz;
  for (const MapPoint& p : points) {
    lo = lo.cwiseMin(p.xyz);
    hi = hi.cwiseMax(p.xyz);
  }
  const double extent = std::max((hi - lo).maxCoeff(), 1e-6);
  // 21 bits per axis: no voxel below extent / 2^20; one voxel holds all.
  double small = std::log(extent / (1 << 20)), large = std::log(2 * extent);
  std::vector<std::size_t> best = FirstPerVoxel(points, lo, 2 * extent, budget);
  for (int it = 0; it < 30; ++it) {
    const double mid = 0.5 * (small + large);
    std::vector<std::size_t> kept = FirstPerVoxel(points, lo, std::exp(mid), budget);
    if (kept.empty()) {
      small = mid;
    } else {
      large = mid;
      best = std::move(kept);
    }
  }
  return best;
}

// Median distance from a reference camera to its nearest neighbour, for the
// frustums' size (0.8 of it; at most 2,000 cameras sampled).
double FrustumSize(const std::vector<ViewMap>& maps) {
  std::vector<Eigen::Vector3d> c;
  for (const ViewMap& m : maps) {
    for (const MapImage& im : m.map->images) c.push_back(im.pose.Center());
  }
  const std::size_t step = std::max<std::size_t>(1, c.size() / 2000);
  std::vector<double> nearest;
  for (std::size_t i = 0; i < c.size(); i += step) {
    double best = HUGE_VAL;
    for (std::size_t j = 0; j < c.size(); ++j) {
      const double d = (c[i] - c[j]).norm();
      if (j != i && d > 1e-6) best = std::min(best, d);
    }
    if (std::isfinite(best)) nearest.push_back(best);
  }
  if (nearest.empty()) return 1.0;
  std::nth_element(nearest.begin(), nearest.begin() + nearest.size() / 2, nearest.end());
  return std::clamp(0.8 * nearest[nearest.size() / 2], 0.05, 50.0);
}

std::string Base64(const std::string& bytes) {
  static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      v = (v << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    }
    for (std::size_t k = 0; k < 4; ++k) out += k <= n ? kDigits[(v >> (18 - 6 * k)) & 63] : '=';
  }
  return out;
}

// The buffers one after another, each starting at a multiple of 4 (a
// Float32Array's offset must be).
class Buffers {
 public:
  template <typename T>
  json Add(const std::vector<T>& values) {
    while (bytes_.size() % 4 != 0) bytes_ += '\0';
    const std::size_t offset = bytes_.size();
    bytes_.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
    return {{"offset", offset}, {"count", values.size()}};
  }
  const std::string& Bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

// A thumbnail of `image` as images/NAME.jpg in `dir`; the page's relative
// path, or empty (with a warning) when the image cannot be read.
std::string Thumbnail(const fs::path& image, const fs::path& dir, const std::string& name, int width,
                      std::map<fs::path, std::string>* done) {
  if (image.empty()) return "";
  const auto it = done->find(image);
  if (it != done->end()) return it->second;
  std::string rel;
  const cv::Mat m = cv::imread(image.string(), cv::IMREAD_COLOR);
  if (m.empty()) {
    spdlog::warn("view: {}: cannot read the image; the panel shows none", image.string());
  } else {
    cv::Mat small = m;
    if (m.cols > width) cv::resize(m, small, cv::Size(width, std::max(1, m.rows * width / m.cols)), 0, 0, cv::INTER_AREA);
    rel = "images/" + name + ".jpg";
    std::vector<unsigned char> jpg;
    cv::imencode(".jpg", small, jpg, {cv::IMWRITE_JPEG_QUALITY, 85});
    WriteFileAtomically(dir / rel, std::string(jpg.begin(), jpg.end()));
  }
  (*done)[image] = rel;
  return rel;
}

bool Finite(const Pose& p) {
  return p.Quaternion().coeffs().allFinite() && p.Translation().allFinite();
}

void CopyFile(const fs::path& from, const fs::path& to) {
  const std::string bytes = ReadWholeFile(from);
  if (bytes.empty()) throw InputError::InFile(from.string(), "cannot read three.js (install libjs-three)");
  WriteFileAtomically(to, bytes);
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
  return text;
}

std::string EscapeHtml(const std::string& text) {
  return Replace(Replace(Replace(Replace(text, "&", "&amp;"), "<", "&lt;"), ">", "&gt;"), "\"", "&quot;");
}

void WriteInto(const fs::path& dir, const std::vector<ViewMap>& maps, const std::vector<ViewQueryGroup>& groups,
               const MapViewOptions& options, MapViewCounts* counts) {
  const ViewFrame frame = FrameOf(maps);
  std::size_t total_points = 0;
  for (const ViewMap& m : maps) total_points += m.map->points.size();

  std::vector<float> points, cameras, queries, truth;
  std::vector<std::uint8_t> colours;
  bool coloured = false;
  json map_list = json::array();
  for (const ViewMap& m : maps) {
    // Each map keeps its share of the budget.
    const std::size_t share =
        total_points <= options.max_points
            ? m.map->points.size()
            : static_cast<std::size_t>(static_cast<double>(options.max_points) * m.map->points.size() / total_points);
    const std::size_t first_point = points.size() / 3;
    for (const std::size_t i : VoxelSubsample(m.map->points, share)) {
      const MapPoint& p = m.map->points[i];
      const Eigen::Vector3f v = frame.Point(p.xyz);
      points.insert(points.end(), {v.x(), v.y(), v.z()});
      colours.insert(colours.end(), p.rgb.begin(), p.rgb.end());
      coloured = coloured || p.rgb[0] || p.rgb[1] || p.rgb[2];
    }
    const std::size_t first_camera = cameras.size() / kCameraFloats;
    for (const MapImage& im : m.map->images) AppendCamera(frame, im.pose, m.map->cameras.at(im.camera).camera, &cameras);
    map_list.push_back({{"label", m.label},
                        {"points", {first_point, points.size() / 3 - first_point}},
                        {"cameras", {first_camera, cameras.size() / kCameraFloats - first_camera}}});
  }
  counts->points = points.size() / 3;
  counts->cameras = cameras.size() / kCameraFloats;

  fs::create_directories(dir / "images");
  std::map<fs::path, std::string> thumbnails;
  json group_list = json::array(), query_list = json::array();
  const Camera& fallback_camera = maps.front().map->cameras.at(0).camera;
  for (const ViewQueryGroup& g : groups) {
    const std::size_t first = query_list.size();
    for (const ViewQuery& q : g.queries) {
      if (!Finite(q.estimate) || (q.truth && !Finite(*q.truth))) {
        throw InputError("view: the pose of query " + q.name + " (" + g.method + ") is not finite");
      }
      const ViewErrorClass c = ClassifyViewQuery(q);
      AppendCamera(frame, q.estimate, q.camera ? *q.camera : fallback_camera, &queries);
      const Eigen::Vector3f t = frame.Point(q.truth ? q.truth->Center() : q.estimate.Center());
      truth.insert(truth.end(), {t.x(), t.y(), t.z()});
      json info = {{"name", q.name},
                   {"method", g.method},
                   {"class", static_cast<int>(c)},
                   {"status", q.status},
                   {"inliers", q.inliers},
                   {"truth", q.truth.has_value()},
                   {"reference", q.reference},
                   {"position_error_m", nullptr},
                   {"rotation_error_deg", nullptr}};
      if (q.truth) {
        const PoseError e = ComputePoseError(q.estimate, *q.truth);
        info["position_error_m"] = e.position_m;
        info["rotation_error_deg"] = e.rotation_deg;
      }
      const std::string n = std::to_string(thumbnails.size());
      info["image"] = Thumbnail(q.image, dir, "i" + n, options.thumbnail_width, &thumbnails);
      info["reference_image"] =
          Thumbnail(q.reference_image, dir, "i" + std::to_string(thumbnails.size()), options.thumbnail_width, &thumbnails);
      query_list.push_back(std::move(info));
    }
    group_list.push_back({{"method", g.method}, {"slice", g.slice}, {"queries", {first, query_list.size() - first}}});
  }
  counts->queries = query_list.size();

  json classes = json::array();
  for (const ClassStyle& s : kClassStyles) classes.push_back({{"label", s.label}, {"colour", s.colour}});
  Buffers buffers;
  json meta = {{"version", 1},
               {"frustum_m", FrustumSize(maps)},
               {"colour", coloured ? "rgb" : "height"},
               {"classes", classes},
               {"maps", map_list},
               {"groups", group_list},
               {"queries", query_list}};
  meta["buffers"] = {{"points", buffers.Add(points)},
                     {"colours", buffers.Add(colours)},
                     {"cameras", buffers.Add(cameras)},
                     {"queries", buffers.Add(queries)},
                     {"truth", buffers.Add(truth)}};
  WriteFileAtomically(dir / "view-data.js", "window.PROCA_VIEW = {\"meta\": " + meta.dump() + ",\n\"data\": \"" +
                                                Base64(buffers.Bytes()) + "\"};\n");
  WriteFileAtomically(dir / "view.js", MapViewPageScript());
  WriteFileAtomically(dir / "index.html", Replace(MapViewPageHtml(), "{{title}}", EscapeHtml(options.title)));
  CopyFile(ThreeJsFolder() / "three.min.js", dir / "three.min.js");
  CopyFile(ThreeJsFolder() / "examples" / "js" / "controls" / "OrbitControls.js", dir / "OrbitControls.js");
}

}  // namespace

fs::path ThreeJsFolder() { return PROCA_THREE_JS_DIR; }

ViewErrorClass ClassifyViewQuery(const ViewQuery& q) {
  if (q.status == "fallback" || q.status == "failed") return ViewErrorClass::kFallback;
  if (!q.truth) return ViewErrorClass::kUnknown;
  const PoseError e = ComputePoseError(q.estimate, *q.truth);
  for (std::size_t i = 0; i < kBenchmarkThresholds.size(); ++i) {
    if (IsWithin(e, kBenchmarkThresholds[i])) return static_cast<ViewErrorClass>(i);
  }
  return ViewErrorClass::kBeyond;
}

MapViewCounts WriteMapView(const fs::path& dir, const std::vector<ViewMap>& maps,
                           const std::vector<ViewQueryGroup>& groups, const MapViewOptions& options) {
  if (maps.empty()) throw InputError("view: no map to show");
  for (const ViewMap& m : maps) {
    if (m.map == nullptr || m.map->images.empty() || m.map->cameras.empty()) {
      throw InputError("view: the map " + m.label + " has no reference image");
    }
  }
  for (const char* file : {"three.min.js", "examples/js/controls/OrbitControls.js"}) {
    if (!fs::is_regular_file(ThreeJsFolder() / file)) {
      throw InputError::InFile((ThreeJsFolder() / file).string(),
                               "not found: the view needs three.js (Debian's libjs-three; scripts/install-deps.sh)");
    }
  }
  // An earlier view is replaced; anything else at `dir` is refused.
  std::error_code ec;
  if (fs::exists(dir) && !fs::is_regular_file(dir / "view-data.js") && !(fs::is_directory(dir) && fs::is_empty(dir))) {
    throw InputError::InFile(dir.string(), "exists and is not a proca view; give a new folder");
  }
  const fs::path partial = dir.string() + ".partial";
  fs::remove_all(partial, ec);  // an interrupted run's
  MapViewCounts counts;
  try {
    fs::create_directories(partial);
    WriteInto(partial, maps, groups, options, &counts);
    fs::remove_all(dir);
    fs::rename(partial, dir);
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(partial, ec);
    throw InputError::InFile(dir.string(), std::string("cannot write the view: ") + e.code().message());
  } catch (...) {
    fs::remove_all(partial, ec);
    throw;
  }
  return counts;
}

}  // namespace proca
