#include "mapping/map_store.h"

#include <algorithm>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <type_traits>

#include "core/input_error.h"
#include "core/text_io.h"

namespace proca {
namespace {

constexpr char kMagic[8] = {'P', 'R', 'O', 'C', 'A', 'M', 'A', 'P'};
constexpr std::uint32_t kVersion = 1;

std::uint64_t Checksum(const char* data, std::size_t n) { return Fnv1a64(data, n); }

class Writer {
 public:
  template <typename T>
  void Put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    buf_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void PutBytes(const void* p, std::size_t n) { buf_.append(static_cast<const char*>(p), n); }
  void PutString(const std::string& s) {
    Put<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    buf_.append(s);
  }
  const std::string& str() const { return buf_; }

 private:
  std::string buf_;
};

class Reader {
 public:
  Reader(const char* data, std::size_t size, const std::string& path) : p_(data), end_(data + size), path_(path) {}
  template <typename T>
  T Get() {
    static_assert(std::is_trivially_copyable_v<T>);
    Need(sizeof(T));
    T v;
    std::memcpy(&v, p_, sizeof(T));
    p_ += sizeof(T);
    return v;
  }
  void GetBytes(void* out, std::size_t n) {
    Need(n);
    if (n == 0) return;  // `out` may be an empty vector's null data()
    std::memcpy(out, p_, n);
    p_ += n;
  }
  std::string GetString() {
    const auto n = Get<std::uint32_t>();
    Need(n);
    std::string s(p_, n);
    p_ += n;
    return s;
  }
  // A count of items of at least `min_bytes` each, checked against the rest.
  std::size_t Count(std::size_t min_bytes) {
    const auto n = Get<std::uint64_t>();
    if (min_bytes > 0 && n > static_cast<std::uint64_t>(end_ - p_) / min_bytes) Fail("corrupt count");
    return static_cast<std::size_t>(n);
  }
  bool AtEnd() const { return p_ == end_; }
  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError::InFile(path_, "map store is corrupt: " + what);
  }

 private:
  void Need(std::size_t n) const {
    if (static_cast<std::size_t>(end_ - p_) < n) Fail("truncated record");
  }
  const char* p_;
  const char* end_;
  std::string path_;
};

void Check(const ReferenceMap& map) {
  for (const MapImage& im : map.images) {
    if (im.camera >= map.cameras.size()) throw InputError("map image " + im.name + " has no camera");
    if (im.descriptors.size() != im.keypoints.size() * 128 || im.point_of_keypoint.size() != im.keypoints.size()) {
      throw InputError("map image " + im.name + ": keypoints, descriptors and point ids differ in length");
    }
    for (std::int32_t p : im.point_of_keypoint) {
      if (p != kNoMapPoint && (p < 0 || static_cast<std::size_t>(p) >= map.points.size())) {
        throw InputError("map image " + im.name + " refers to a missing 3D point");
      }
    }
  }
  for (const MapPoint& p : map.points) {
    for (const MapTrackElement& e : p.track) {
      if (e.image >= map.images.size() || e.keypoint >= map.images[e.image].keypoints.size()) {
        throw InputError("map point track refers to a missing observation");
      }
    }
  }
}

}  // namespace

void SaveReferenceMap(const std::filesystem::path& path, const ReferenceMap& map) {
  Check(map);
  Writer w;
  w.Put<std::uint8_t>(map.enu_origin.has_value());
  if (map.enu_origin) {
    w.Put(map.enu_origin->latitude_deg);
    w.Put(map.enu_origin->longitude_deg);
    w.Put(map.enu_origin->altitude_m);
  }
  w.Put<std::uint64_t>(map.cameras.size());
  for (const MapCamera& c : map.cameras) {
    w.PutString(c.key);
    w.Put<std::int32_t>(static_cast<std::int32_t>(c.camera.model()));
    w.Put<std::int32_t>(c.camera.width());
    w.Put<std::int32_t>(c.camera.height());
    for (double p : c.camera.params()) w.Put(p);
  }
  w.Put<std::uint64_t>(map.images.size());
  for (const MapImage& im : map.images) {
    w.PutString(im.name);
    w.Put(im.camera);
    const Eigen::Quaterniond& q = im.pose.Quaternion();
    for (double v : {q.w(), q.x(), q.y(), q.z()}) w.Put(v);
    for (int k = 0; k < 3; ++k) w.Put(im.pose.Translation()[k]);
    w.Put<std::uint64_t>(im.keypoints.size());
    w.PutBytes(im.keypoints.data(), im.keypoints.size() * sizeof(Eigen::Vector2f));
    w.PutBytes(im.descriptors.data(), im.descriptors.size());
    w.PutBytes(im.point_of_keypoint.data(), im.point_of_keypoint.size() * sizeof(std::int32_t));
  }
  w.Put<std::uint64_t>(map.points.size());
  for (const MapPoint& p : map.points) {
    for (int k = 0; k < 3; ++k) w.Put(p.xyz[k]);
    w.PutBytes(p.rgb.data(), 3);
    w.Put(p.error);
    w.Put<std::uint64_t>(p.track.size());
    w.PutBytes(p.track.data(), p.track.size() * sizeof(MapTrackElement));
  }
  AtomicFileWriter file(path);
  std::ostream& out = file.Stream();
  out.write(kMagic, sizeof(kMagic));
  const std::uint32_t version = kVersion;
  const std::uint64_t size = w.str().size(), sum = Checksum(w.str().data(), w.str().size());
  out.write(reinterpret_cast<const char*>(&version), sizeof(version));
  out.write(reinterpret_cast<const char*>(&size), sizeof(size));
  out.write(reinterpret_cast<const char*>(&sum), sizeof(sum));
  out.write(w.str().data(), static_cast<std::streamsize>(w.str().size()));
  file.Commit();
}

ReferenceMap LoadReferenceMap(const std::filesystem::path& path) {
  const std::string p = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError::InFile(p, "is a folder, not a map store file (give the map folder or its map.proca file)");
  }
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError::InFile(p, "cannot open map store");
  // One read into one buffer: the store is tens of MB for a slice.
  std::string bytes(static_cast<std::size_t>(in.tellg()), '\0');
  in.seekg(0);
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!in) throw InputError::InFile(p, "cannot read map store");
  constexpr std::size_t kHeader = sizeof(kMagic) + 4 + 8 + 8;
  if (bytes.size() < kHeader || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    throw InputError::InFile(p, "not a proca map store");
  }
  std::uint32_t version;
  std::uint64_t size, sum;
  std::memcpy(&version, bytes.data() + 8, 4);
  std::memcpy(&size, bytes.data() + 12, 8);
  std::memcpy(&sum, bytes.data() + 20, 8);
  if (version != kVersion) {
    throw InputError::InFile(p, "map store version " + std::to_string(version) + " (this proca reads " +
                                    std::to_string(kVersion) + ")");
  }
  if (bytes.size() - kHeader < size) throw InputError::InFile(p, "map store is truncated");
  if (bytes.size() - kHeader > size) {
    throw InputError::InFile(p, "map store has " + std::to_string(bytes.size() - kHeader - size) +
                                    " bytes after its end (appended to?)");
  }
  if (Checksum(bytes.data() + kHeader, size) != sum) throw InputError::InFile(p, "map store checksum mismatch");
  Reader r(bytes.data() + kHeader, size, p);
  ReferenceMap map;
  if (r.Get<std::uint8_t>()) {
    GeodeticPoint origin;
    origin.latitude_deg = r.Get<double>();
    origin.longitude_deg = r.Get<double>();
    origin.altitude_m = r.Get<double>();
    map.enu_origin = origin;
  }
  const std::size_t nc = r.Count(16);
  for (std::size_t i = 0; i < nc; ++i) {
    std::string key = r.GetString();
    const auto model = r.Get<std::int32_t>();
    const auto w = r.Get<std::int32_t>(), h = r.Get<std::int32_t>();
    try {
      const CameraModel m = CameraModelFromId(model);
      std::vector<double> params(CameraModelNumParams(m));
      for (double& v : params) v = r.Get<double>();
      map.cameras.push_back({std::move(key), Camera(m, w, h, std::move(params))});
    } catch (const InputError& e) {
      r.Fail(e.what());
    }
  }
  const std::size_t ni = r.Count(4 + 4 + 56 + 8);
  map.images.resize(ni);
  for (MapImage& im : map.images) {
    im.name = r.GetString();
    im.camera = r.Get<std::uint32_t>();
    double q[4], t[3];
    for (double& v : q) v = r.Get<double>();
    for (double& v : t) v = r.Get<double>();
    const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
    if (!(quat.norm() > 0.5)) r.Fail("bad quaternion");
    im.pose = Pose(quat, Eigen::Vector3d(t[0], t[1], t[2]));
    const std::size_t nk = r.Count(8 + 128 + 4);
    im.keypoints.resize(nk);
    im.descriptors.resize(nk * 128);
    im.point_of_keypoint.resize(nk);
    r.GetBytes(im.keypoints.data(), nk * sizeof(Eigen::Vector2f));
    r.GetBytes(im.descriptors.data(), nk * 128);
    r.GetBytes(im.point_of_keypoint.data(), nk * sizeof(std::int32_t));
  }
  const std::size_t np = r.Count(24 + 3 + 4 + 8);
  map.points.resize(np);
  for (MapPoint& pt : map.points) {
    for (int k = 0; k < 3; ++k) pt.xyz[k] = r.Get<double>();
    r.GetBytes(pt.rgb.data(), 3);
    pt.error = r.Get<float>();
    const std::size_t nt = r.Count(sizeof(MapTrackElement));
    pt.track.resize(nt);
    r.GetBytes(pt.track.data(), nt * sizeof(MapTrackElement));
  }
  if (!r.AtEnd()) r.Fail("trailing bytes");
  try {
    Check(map);
  } catch (const InputError& e) {
    r.Fail(e.what());
  }
  return map;
}

std::string MapFingerprint(const ReferenceMap& map) {
  std::uint64_t h = kFnv1aOffset;
  for (const MapCamera& c : map.cameras) {
    h = Fnv1a64(c.key.data(), c.key.size(), h);
    h = Fnv1a64(c.camera.params().data(), c.camera.params().size() * sizeof(double), h);
  }
  for (const MapImage& im : map.images) {
    h = Fnv1a64(im.name.data(), im.name.size() + 1, h);
    const Eigen::Matrix<double, 3, 4> m = im.pose.Matrix();
    h = Fnv1a64(m.data(), sizeof(double) * 12, h);
  }
  const std::uint64_t points = map.points.size();
  h = Fnv1a64(&points, sizeof points, h);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

MapStats ComputeMapStats(const ReferenceMap& map) {
  MapStats s;
  s.images = map.images.size();
  s.points = map.points.size();
  double err = 0;
  for (const MapPoint& p : map.points) {
    s.observations += p.track.size();
    for (const MapTrackElement& e : p.track) {
      const MapImage& im = map.images[e.image];
      const auto px = map.cameras[im.camera].camera.Project(im.pose.Transform(p.xyz));
      err += px ? (*px - im.keypoints[e.keypoint].cast<double>()).norm() : 0.0;
    }
  }
  for (const MapImage& im : map.images) {
    if (std::all_of(im.point_of_keypoint.begin(), im.point_of_keypoint.end(),
                    [](std::int32_t p) { return p == kNoMapPoint; })) {
      s.images_without_points.push_back(im.name);
    }
  }
  if (s.points > 0) s.mean_track_length = static_cast<double>(s.observations) / s.points;
  if (s.observations > 0) s.mean_reprojection_error_px = err / s.observations;
  if (s.images > 0) s.observations_per_image = static_cast<double>(s.observations) / s.images;
  return s;
}

}  // namespace proca
