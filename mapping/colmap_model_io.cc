#include "mapping/colmap_model.h"

#include <cstring>
#include <fstream>
#include <sstream>
#include <type_traits>

#include "core/input_error.h"
#include "core/text_io.h"
#include "dataset/camera_list_io.h"

namespace fs = std::filesystem;

namespace proca {
namespace {

// ---------------------------------------------------------------- binary

// Little-endian reads with truncation checks. Counts read from the file are
// checked against the bytes left so a corrupt count cannot allocate wildly.
class BinaryReader {
 public:
  explicit BinaryReader(const fs::path& path) : path_(path.string()), in_(path, std::ios::binary) {
    if (!in_) throw InputError::InFile(path_, "cannot open for reading");
    in_.seekg(0, std::ios::end);
    size_ = static_cast<std::uint64_t>(in_.tellg());
    in_.seekg(0);
  }

  template <typename T>
  T Read() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    in_.read(reinterpret_cast<char*>(&value), sizeof(T));
    if (!in_) Fail("truncated");
    return value;
  }

  std::string ReadCString() {
    std::string s;
    char c;
    while (in_.get(c)) {
      if (c == '\0') return s;
      s.push_back(c);
    }
    Fail("truncated inside a name");
  }

  // A count of records of at least `min_record_bytes` each.
  std::uint64_t ReadCount(std::size_t min_record_bytes) {
    const std::uint64_t n = Read<std::uint64_t>();
    if (n > Remaining() / min_record_bytes) {
      Fail("count " + std::to_string(n) + " exceeds the file size (corrupt or truncated)");
    }
    return n;
  }

  void ExpectEnd() {
    if (Remaining() != 0) Fail(std::to_string(Remaining()) + " unexpected trailing bytes");
  }

  [[noreturn]] void Fail(const std::string& message) const {
    throw InputError::InFile(path_, message + " at byte " + std::to_string(Offset()));
  }

 private:
  std::uint64_t Offset() const {
    const auto pos = const_cast<std::ifstream&>(in_).tellg();
    return pos < 0 ? size_ : static_cast<std::uint64_t>(pos);
  }
  std::uint64_t Remaining() const { return size_ - Offset(); }

  std::string path_;
  std::ifstream in_;
  std::uint64_t size_ = 0;
};

template <typename T>
void Put(std::ostream& out, T value) {
  static_assert(std::is_trivially_copyable_v<T>);
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

void ReadCamerasBinary(const fs::path& path, ColmapModel* model) {
  BinaryReader in(path);
  const std::uint64_t n = in.ReadCount(4 + 4 + 8 + 8);
  for (std::uint64_t i = 0; i < n; ++i) {
    const auto id = in.Read<std::uint32_t>();
    const auto model_id = in.Read<std::int32_t>();
    const auto width = in.Read<std::uint64_t>();
    const auto height = in.Read<std::uint64_t>();
    CameraModel m;
    try {
      m = CameraModelFromId(model_id);
    } catch (const InputError& e) {
      in.Fail(std::string("camera ") + std::to_string(id) + ": " + e.what());
    }
    std::vector<double> params(CameraModelNumParams(m));
    for (double& p : params) p = in.Read<double>();
    if (width > 1000000 || height > 1000000) in.Fail("camera " + std::to_string(id) + ": bad size");
    try {
      const bool inserted =
          model->cameras
              .emplace(id, Camera(m, static_cast<int>(width), static_cast<int>(height), params))
              .second;
      if (!inserted) in.Fail("camera " + std::to_string(id) + " appears twice");
    } catch (const InputError& e) {
      in.Fail(std::string("camera ") + std::to_string(id) + ": " + e.what());
    }
  }
  in.ExpectEnd();
}

void ReadImagesBinary(const fs::path& path, ColmapModel* model) {
  BinaryReader in(path);
  const std::uint64_t n = in.ReadCount(4 + 7 * 8 + 4 + 1 + 8);
  for (std::uint64_t i = 0; i < n; ++i) {
    ColmapImage image;
    image.id = in.Read<std::uint32_t>();
    double q[4], t[3];
    for (double& v : q) v = in.Read<double>();
    for (double& v : t) v = in.Read<double>();
    const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
    if (!(quat.norm() > 1e-12) || !quat.coeffs().allFinite()) {
      in.Fail("image " + std::to_string(image.id) + " has an invalid quaternion");
    }
    image.pose = Pose(quat, Eigen::Vector3d(t[0], t[1], t[2]));
    image.camera_id = in.Read<std::uint32_t>();
    image.name = in.ReadCString();
    const std::uint64_t n2d = in.ReadCount(8 + 8 + 8);
    image.points2d.resize(n2d);
    image.point3d_ids.resize(n2d);
    for (std::uint64_t k = 0; k < n2d; ++k) {
      image.points2d[k].x() = in.Read<double>();
      image.points2d[k].y() = in.Read<double>();
      image.point3d_ids[k] = in.Read<std::uint64_t>();
    }
    const std::uint32_t id = image.id;
    if (!model->images.emplace(id, std::move(image)).second) {
      in.Fail("image " + std::to_string(id) + " appears twice");
    }
  }
  in.ExpectEnd();
}

void ReadPointsBinary(const fs::path& path, ColmapModel* model) {
  BinaryReader in(path);
  const std::uint64_t n = in.ReadCount(8 + 3 * 8 + 3 + 8 + 8);
  for (std::uint64_t i = 0; i < n; ++i) {
    ColmapPoint3D p;
    p.id = in.Read<std::uint64_t>();
    for (int k = 0; k < 3; ++k) p.xyz[k] = in.Read<double>();
    for (int k = 0; k < 3; ++k) p.rgb[k] = in.Read<std::uint8_t>();
    p.error = in.Read<double>();
    const std::uint64_t len = in.ReadCount(4 + 4);
    p.track.resize(len);
    for (ColmapTrackElement& e : p.track) {
      e.image_id = in.Read<std::uint32_t>();
      e.point2d_idx = in.Read<std::uint32_t>();
    }
    const std::uint64_t id = p.id;
    if (!model->points3d.emplace(id, std::move(p)).second) {
      in.Fail("point " + std::to_string(id) + " appears twice");
    }
  }
  in.ExpectEnd();
}

void WriteBinary(const fs::path& dir, const ColmapModel& model) {
  {
    AtomicFileWriter file(dir / "cameras.bin");
    std::ostream& out = file.Stream();
    Put<std::uint64_t>(out, model.cameras.size());
    for (const auto& [id, cam] : model.cameras) {
      Put<std::uint32_t>(out, id);
      Put<std::int32_t>(out, static_cast<std::int32_t>(cam.model()));
      Put<std::uint64_t>(out, static_cast<std::uint64_t>(cam.width()));
      Put<std::uint64_t>(out, static_cast<std::uint64_t>(cam.height()));
      for (double p : cam.params()) Put<double>(out, p);
    }
    file.Commit();
  }
  {
    AtomicFileWriter file(dir / "images.bin");
    std::ostream& out = file.Stream();
    Put<std::uint64_t>(out, model.images.size());
    for (const auto& [id, image] : model.images) {
      Put<std::uint32_t>(out, id);
      const Eigen::Quaterniond& q = image.pose.Quaternion();
      for (double v : {q.w(), q.x(), q.y(), q.z()}) Put<double>(out, v);
      for (int k = 0; k < 3; ++k) Put<double>(out, image.pose.Translation()[k]);
      Put<std::uint32_t>(out, image.camera_id);
      out.write(image.name.c_str(), static_cast<std::streamsize>(image.name.size() + 1));
      Put<std::uint64_t>(out, image.points2d.size());
      for (std::size_t k = 0; k < image.points2d.size(); ++k) {
        Put<double>(out, image.points2d[k].x());
        Put<double>(out, image.points2d[k].y());
        Put<std::uint64_t>(out, image.point3d_ids[k]);
      }
    }
    file.Commit();
  }
  {
    AtomicFileWriter file(dir / "points3D.bin");
    std::ostream& out = file.Stream();
    Put<std::uint64_t>(out, model.points3d.size());
    for (const auto& [id, p] : model.points3d) {
      Put<std::uint64_t>(out, id);
      for (int k = 0; k < 3; ++k) Put<double>(out, p.xyz[k]);
      for (int k = 0; k < 3; ++k) Put<std::uint8_t>(out, p.rgb[k]);
      Put<double>(out, p.error);
      Put<std::uint64_t>(out, p.track.size());
      for (const ColmapTrackElement& e : p.track) {
        Put<std::uint32_t>(out, e.image_id);
        Put<std::uint32_t>(out, e.point2d_idx);
      }
    }
    file.Commit();
  }
}

// ------------------------------------------------------------------ text

std::uint32_t ReadId32(const TextRecordReader& r, std::size_t i, const char* what) {
  const std::int64_t v = r.Int(i, what);
  if (v < 0 || v > 0xFFFFFFFFll) r.Fail(std::string(what) + " out of range");
  return static_cast<std::uint32_t>(v);
}

void ReadCamerasText(const fs::path& path, ColmapModel* model) {
  TextRecordReader r(path);
  while (r.Next()) {
    const std::uint32_t id = ReadId32(r, 0, "CAMERA_ID");
    if (!model->cameras.emplace(id, ParseCameraFields(r)).second) {
      r.Fail("camera " + std::to_string(id) + " appears twice");
    }
  }
}

void ReadImagesText(const fs::path& path, ColmapModel* model) {
  TextRecordReader r(path);
  while (r.Next()) {
    r.ExpectFields(10, "IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME");
    ColmapImage image;
    image.id = ReadId32(r, 0, "IMAGE_ID");
    const Eigen::Quaterniond q(r.Double(1, "QW"), r.Double(2, "QX"), r.Double(3, "QY"),
                               r.Double(4, "QZ"));
    if (!(q.norm() > 1e-12)) r.Fail("zero quaternion");
    image.pose = Pose(q, Eigen::Vector3d(r.Double(5, "TX"), r.Double(6, "TY"), r.Double(7, "TZ")));
    image.camera_id = ReadId32(r, 8, "CAMERA_ID");
    image.name = std::string(r.Field(9));
    // The next physical line holds the keypoints, and may be empty.
    if (!r.NextLine()) {
      r.Fail("image " + std::to_string(image.id) + " has no POINTS2D line (one must follow, "
             "even if empty)");
    }
    if (r.NumFields() % 3 != 0) r.Fail("POINTS2D line must hold triples X Y POINT3D_ID");
    for (std::size_t k = 0; k < r.NumFields(); k += 3) {
      image.points2d.emplace_back(r.Double(k, "X"), r.Double(k + 1, "Y"));
      const std::int64_t pid = r.Int(k + 2, "POINT3D_ID");
      if (pid < -1) r.Fail("POINT3D_ID must be -1 or a point id");
      image.point3d_ids.push_back(pid == -1 ? kNoPoint3D : static_cast<std::uint64_t>(pid));
    }
    const std::uint32_t id = image.id;
    if (!model->images.emplace(id, std::move(image)).second) {
      r.Fail("image " + std::to_string(id) + " appears twice");
    }
  }
}

void ReadPointsText(const fs::path& path, ColmapModel* model) {
  TextRecordReader r(path);
  while (r.Next()) {
    r.ExpectAtLeastFields(8, "POINT3D_ID X Y Z R G B ERROR TRACK[]");
    if ((r.NumFields() - 8) % 2 != 0) r.Fail("TRACK must hold pairs IMAGE_ID POINT2D_IDX");
    ColmapPoint3D p;
    const std::int64_t id = r.Int(0, "POINT3D_ID");
    if (id < 0) r.Fail("POINT3D_ID must not be negative");
    p.id = static_cast<std::uint64_t>(id);
    p.xyz = Eigen::Vector3d(r.Double(1, "X"), r.Double(2, "Y"), r.Double(3, "Z"));
    for (int k = 0; k < 3; ++k) {
      const std::int64_t c = r.Int(4 + k, "colour");
      if (c < 0 || c > 255) r.Fail("colour must be 0-255");
      p.rgb[k] = static_cast<std::uint8_t>(c);
    }
    p.error = r.Double(7, "ERROR");
    for (std::size_t k = 8; k < r.NumFields(); k += 2) {
      p.track.push_back({ReadId32(r, k, "IMAGE_ID"), ReadId32(r, k + 1, "POINT2D_IDX")});
    }
    if (!model->points3d.emplace(p.id, std::move(p)).second) {
      r.Fail("point " + std::to_string(id) + " appears twice");
    }
  }
}

void WriteText(const fs::path& dir, const ColmapModel& model) {
  {
    std::ostringstream out;
    out << "# Camera list with one line of data per camera:\n"
        << "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
        << "# Number of cameras: " << model.cameras.size() << '\n';
    for (const auto& [id, cam] : model.cameras) {
      out << id << ' ' << CameraModelName(cam.model()) << ' ' << cam.width() << ' '
          << cam.height();
      for (double p : cam.params()) out << ' ' << FormatDouble(p);
      out << '\n';
    }
    WriteFileAtomically(dir / "cameras.txt", out.str());
  }
  {
    std::ostringstream out;
    std::size_t observations = 0;
    for (const auto& [id, image] : model.images) observations += image.points2d.size();
    out << "# Image list with two lines of data per image:\n"
        << "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
        << "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
        << "# Number of images: " << model.images.size()
        << ", mean observations per image: "
        << (model.images.empty() ? 0.0
                                 : static_cast<double>(observations) / model.images.size())
        << '\n';
    for (const auto& [id, image] : model.images) {
      const Eigen::Quaterniond& q = image.pose.Quaternion();
      const Eigen::Vector3d& t = image.pose.Translation();
      out << id << ' ' << FormatDouble(q.w()) << ' ' << FormatDouble(q.x()) << ' '
          << FormatDouble(q.y()) << ' ' << FormatDouble(q.z()) << ' ' << FormatDouble(t.x())
          << ' ' << FormatDouble(t.y()) << ' ' << FormatDouble(t.z()) << ' ' << image.camera_id
          << ' ' << image.name << '\n';
      for (std::size_t k = 0; k < image.points2d.size(); ++k) {
        if (k > 0) out << ' ';
        out << FormatDouble(image.points2d[k].x()) << ' ' << FormatDouble(image.points2d[k].y())
            << ' ';
        if (image.point3d_ids[k] == kNoPoint3D) {
          out << -1;
        } else {
          out << image.point3d_ids[k];
        }
      }
      out << '\n';  // exactly one POINTS2D line per image, possibly empty
    }
    WriteFileAtomically(dir / "images.txt", out.str());
  }
  {
    std::ostringstream out;
    out << "# 3D point list with one line of data per point:\n"
        << "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
        << "# Number of points: " << model.points3d.size() << '\n';
    for (const auto& [id, p] : model.points3d) {
      out << id << ' ' << FormatDouble(p.xyz.x()) << ' ' << FormatDouble(p.xyz.y()) << ' '
          << FormatDouble(p.xyz.z()) << ' ' << int(p.rgb[0]) << ' ' << int(p.rgb[1]) << ' '
          << int(p.rgb[2]) << ' ' << FormatDouble(p.error);
      for (const ColmapTrackElement& e : p.track) out << ' ' << e.image_id << ' ' << e.point2d_idx;
      out << '\n';
    }
    WriteFileAtomically(dir / "points3D.txt", out.str());
  }
}

// ------------------------------------------------------------ shared

void CheckReferences(const fs::path& dir, const ColmapModel& model) {
  for (const auto& [id, image] : model.images) {
    if (model.cameras.count(image.camera_id) == 0) {
      throw InputError::InFile(dir.string(), "image " + std::to_string(id) + " (" + image.name +
                                                 ") refers to missing camera " +
                                                 std::to_string(image.camera_id));
    }
  }
}

void CheckWritable(const ColmapModel& model) {
  for (const auto& [id, image] : model.images) {
    if (image.name.empty() || image.name.find_first_of(" \t\r\n") != std::string::npos) {
      throw InputError("COLMAP image name '" + image.name + "' is empty or contains whitespace");
    }
    if (image.points2d.size() != image.point3d_ids.size()) {
      throw InputError("image " + image.name + ": points2d and point3d_ids differ in length");
    }
  }
}

bool Exists(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

}  // namespace

ColmapModel ReadColmapModel(const fs::path& dir) {
  if (Exists(dir / "cameras.bin") && Exists(dir / "images.bin")) {
    return ReadColmapModel(dir, ColmapModelFormat::kBinary);
  }
  if (Exists(dir / "cameras.txt") && Exists(dir / "images.txt")) {
    return ReadColmapModel(dir, ColmapModelFormat::kText);
  }
  throw InputError::InFile(dir.string(),
                           "no COLMAP model (cameras and images as .bin or .txt) in this folder");
}

ColmapModel ReadColmapModel(const fs::path& dir, ColmapModelFormat format) {
  ColmapModel model;
  if (format == ColmapModelFormat::kBinary) {
    ReadCamerasBinary(dir / "cameras.bin", &model);
    ReadImagesBinary(dir / "images.bin", &model);
    if (Exists(dir / "points3D.bin")) ReadPointsBinary(dir / "points3D.bin", &model);
  } else {
    ReadCamerasText(dir / "cameras.txt", &model);
    ReadImagesText(dir / "images.txt", &model);
    if (Exists(dir / "points3D.txt")) ReadPointsText(dir / "points3D.txt", &model);
  }
  CheckReferences(dir, model);
  return model;
}

void WriteColmapModel(const fs::path& dir, const ColmapModel& model, ColmapModelFormat format) {
  CheckWritable(model);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError::InFile(dir.string(), "cannot create folder: " + ec.message());
  if (format == ColmapModelFormat::kBinary) {
    WriteBinary(dir, model);
  } else {
    WriteText(dir, model);
  }
}

}  // namespace proca
