#include "mapping/map_export.h"

#include <cstdint>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <system_error>

#include "core/input_error.h"
#include "core/text_io.h"

namespace proca {
namespace fs = std::filesystem;

namespace {

constexpr const char* kKaptureHeader = "# kapture format: 1.1\n";
constexpr const char* kFeatureType = "RootSIFT";

std::string Csv(double v) { return FormatDouble(v); }

std::string PoseCsv(const Pose& pose) {
  const Eigen::Quaterniond& q = pose.Quaternion();
  const Eigen::Vector3d& t = pose.Translation();
  return Csv(q.w()) + ", " + Csv(q.x()) + ", " + Csv(q.y()) + ", " + Csv(q.z()) + ", " + Csv(t.x()) + ", " +
         Csv(t.y()) + ", " + Csv(t.z());
}

std::string CameraCsv(const Camera& c) {
  std::string s =
      std::string(CameraModelName(c.model())) + ", " + std::to_string(c.width()) + ", " + std::to_string(c.height());
  for (double p : c.params()) s += ", " + Csv(p);
  return s;
}

// kapture's text files are comma separated: a name with a comma cannot be written.
void CheckName(const std::string& name) {
  if (name.find(',') != std::string::npos || name.find('\n') != std::string::npos) {
    throw InputError("image name '" + name + "' holds a comma, which kapture's text files cannot carry");
  }
}

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  WriteFileAtomically(path, text);
}

template <typename T>
void WriteBinary(const fs::path& path, const std::vector<T>& values) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(values.data()), static_cast<std::streamsize>(values.size() * sizeof(T)));
  if (!out) throw InputError::InFile(path.string(), "cannot write");
}

void PlaceImage(const fs::path& source, const fs::path& target, bool copy) {
  if (!fs::is_regular_file(source)) throw InputError::InFile(source.string(), "image to export does not exist");
  fs::create_directories(target.parent_path());
  std::error_code ec;
  if (copy) {
    fs::copy_file(source, target, ec);
  } else {
    fs::create_symlink(fs::absolute(source), target, ec);
  }
  if (ec)
    throw InputError::InFile(target.string(),
                             "cannot " + std::string(copy ? "copy" : "link") + " the image: " + ec.message());
}

// `write` fills OUT.partial, which is renamed to OUT when complete and
// removed if writing fails; an existing OUT is refused.
void ExportInto(const fs::path& out, const std::function<void(const fs::path&)>& write) {
  if (fs::exists(out)) throw InputError::InFile(out.string(), "exists; export into a new folder");
  const fs::path partial = out.string() + ".partial";
  std::error_code ec;
  fs::remove_all(partial, ec);  // an interrupted export's
  fs::create_directories(partial, ec);
  if (ec) throw InputError::InFile(partial.string(), "cannot create: " + ec.message());
  try {
    write(partial);
  } catch (...) {
    fs::remove_all(partial, ec);
    throw;
  }
  fs::rename(partial, out, ec);
  if (ec) {
    const std::string reason = ec.message();
    fs::remove_all(partial, ec);  // whole or absent
    throw InputError::InFile(out.string(), "cannot rename the finished export into place: " + reason);
  }
}

void WriteKaptureInto(const ReferenceMap& map, const fs::path& map_images, const std::vector<ExportQuery>& queries,
                      const fs::path& dir, const MapExportOptions& options) {
  const fs::path data = dir / "sensors" / "records_data";
  std::ostringstream sensors, trajectories, records;
  sensors << kKaptureHeader << "# sensor_device_id, name, sensor_type, [sensor_params]+\n";
  trajectories << kKaptureHeader << "# timestamp, device_id, qw, qx, qy, qz, tx, ty, tz\n";
  records << kKaptureHeader << "# timestamp, device_id, image_path\n";
  for (const MapCamera& c : map.cameras) {
    sensors << "map_" << c.key << ", " << c.key << ", camera, " << CameraCsv(c.camera) << "\n";
  }
  std::set<std::string> query_cameras;
  for (const ExportQuery& q : queries) {
    if (query_cameras.insert(q.camera_key).second) {
      sensors << "query_" << q.camera_key << ", " << q.camera_key << ", camera, " << CameraCsv(q.camera) << "\n";
    }
  }
  std::uint32_t timestamp = 0;
  const fs::path keypoints = dir / "reconstruction" / "keypoints" / kFeatureType;
  const fs::path descriptors = dir / "reconstruction" / "descriptors" / kFeatureType;
  for (const MapImage& im : map.images) {
    const std::string path = "mapping/" + im.name;
    const std::string sensor = "map_" + map.cameras.at(im.camera).key;
    trajectories << timestamp << ", " << sensor << ", " << PoseCsv(im.pose) << "\n";
    records << timestamp << ", " << sensor << ", " << path << "\n";
    ++timestamp;
    PlaceImage(map_images / im.name, data / path, options.copy_images);
    std::vector<float> xy;
    for (const Eigen::Vector2f& k : im.keypoints) {
      xy.push_back(k.x());
      xy.push_back(k.y());
    }
    WriteBinary(keypoints / (path + ".kpt"), xy);
    WriteBinary(descriptors / (path + ".desc"), im.descriptors);
  }
  for (const ExportQuery& q : queries) {
    const std::string path = "query/" + q.name;
    trajectories << timestamp << ", query_" << q.camera_key << ", " << PoseCsv(q.pose) << "\n";
    records << timestamp << ", query_" << q.camera_key << ", " << path << "\n";
    ++timestamp;
    PlaceImage(q.image, data / path, options.copy_images);
  }
  WriteText(dir / "sensors" / "sensors.txt", sensors.str());
  WriteText(dir / "sensors" / "trajectories.txt", trajectories.str());
  WriteText(dir / "sensors" / "records_camera.txt", records.str());
  WriteText(keypoints / "keypoints.txt",
            std::string(kKaptureHeader) + "# name, dtype, dsize\n" + kFeatureType + ", float32, 2\n");
  WriteText(descriptors / "descriptors.txt", std::string(kKaptureHeader) +
                                                 "# name, dtype, dsize, keypoints_type, metric_type\n" + kFeatureType +
                                                 ", uint8, 128, " + kFeatureType + ", L2\n");
  std::ostringstream points, observations;
  points << kKaptureHeader << "# X, Y, Z, R, G, B\n";
  observations << kKaptureHeader << "# point3d_id, keypoints_type, [image_path, feature_id]*\n";
  for (std::size_t i = 0; i < map.points.size(); ++i) {
    const MapPoint& p = map.points[i];
    points << Csv(p.xyz.x()) << ", " << Csv(p.xyz.y()) << ", " << Csv(p.xyz.z()) << ", " << int(p.rgb[0]) << ", "
           << int(p.rgb[1]) << ", " << int(p.rgb[2]) << "\n";
    if (p.track.empty()) continue;
    observations << i << ", " << kFeatureType;
    for (const MapTrackElement& t : p.track) {
      observations << ", mapping/" << map.images.at(t.image).name << ", " << t.keypoint;
    }
    observations << "\n";
  }
  WriteText(dir / "reconstruction" / "points3d.txt", points.str());
  WriteText(dir / "reconstruction" / "observations.txt", observations.str());
}

}  // namespace

void WriteKapture(const ReferenceMap& map, const fs::path& map_images, const std::vector<ExportQuery>& queries,
                  const fs::path& out, const MapExportOptions& options) {
  for (const MapImage& im : map.images) CheckName(im.name);
  for (const ExportQuery& q : queries) CheckName(q.name);
  ExportInto(out, [&](const fs::path& dir) { WriteKaptureInto(map, map_images, queries, dir, options); });
}

std::map<std::string, Pose> ReadKaptureImagePoses(const fs::path& kapture) {
  // kapture's lines are comma separated with optional spaces around commas.
  const auto split = [](const std::string& line) {
    std::vector<std::string> fields;
    std::stringstream in(line);
    for (std::string f; std::getline(in, f, ',');) {
      const auto a = f.find_first_not_of(' '), b = f.find_last_not_of(' ');
      fields.push_back(a == std::string::npos ? "" : f.substr(a, b - a + 1));
    }
    return fields;
  };
  const auto read = [&](const fs::path& file, std::size_t fields,
                        const std::function<void(const std::vector<std::string>&, std::size_t)>& row) {
    std::ifstream in(file);
    if (!in) throw InputError::InFile(file.string(), "cannot read");
    std::size_t n = 0;
    for (std::string line; std::getline(in, line);) {
      ++n;
      if (line.empty() || line[0] == '#') continue;
      const std::vector<std::string> f = split(line);
      if (f.size() != fields) {
        throw InputError::InFile(file.string() + ":" + std::to_string(n),
                                 "expected " + std::to_string(fields) + " comma-separated fields");
      }
      row(f, n);
    }
  };
  std::map<std::pair<std::string, std::string>, Pose> pose_of;  // (timestamp, device) -> pose
  const fs::path trajectories = kapture / "sensors" / "trajectories.txt";
  read(trajectories, 9, [&](const std::vector<std::string>& f, std::size_t n) {
    double v[7];
    for (int k = 0; k < 7; ++k) {
      try {
        v[k] = std::stod(f[2 + k]);
      } catch (const std::exception&) {
        throw InputError::InFile(trajectories.string() + ":" + std::to_string(n), "not a number: " + f[2 + k]);
      }
    }
    pose_of[{f[0], f[1]}] =
        Pose(Eigen::Quaterniond(v[0], v[1], v[2], v[3]).normalized(), Eigen::Vector3d(v[4], v[5], v[6]));
  });
  std::map<std::string, Pose> out;
  const fs::path records = kapture / "sensors" / "records_camera.txt";
  read(records, 3, [&](const std::vector<std::string>& f, std::size_t n) {
    const auto it = pose_of.find({f[0], f[1]});
    if (it == pose_of.end()) {
      throw InputError::InFile(records.string() + ":" + std::to_string(n), "no trajectory for " + f[2]);
    }
    out.emplace(f[2], it->second);
  });
  return out;
}

namespace {

void WritePoseListInto(const ReferenceMap& map, const fs::path& map_images, const std::vector<ExportQuery>& queries,
                       const fs::path& dir) {
  const auto row = [](const fs::path& image, const Pose& pose) {
    const Eigen::Quaterniond& q = pose.Quaternion();
    const Eigen::Vector3d c = pose.Center();
    return fs::absolute(image).string() + " " + Csv(q.w()) + " " + Csv(q.x()) + " " + Csv(q.y()) + " " + Csv(q.z()) +
           " " + Csv(c.x()) + " " + Csv(c.y()) + " " + Csv(c.z()) + "\n";
  };
  const auto camera_row = [](const fs::path& image, const Camera& c) {
    std::string s = fs::absolute(image).string() + " " + std::string(CameraModelName(c.model())) + " " +
                    std::to_string(c.width()) + " " + std::to_string(c.height());
    for (double p : c.params()) s += " " + Csv(p);
    return s + "\n";
  };
  std::string reference = "# image_path qw qx qy qz x y z (world-to-camera rotation, camera centre)\n";
  std::string query = reference, cameras = "# image_path MODEL WIDTH HEIGHT PARAMS[]\n";
  for (const MapImage& im : map.images) {
    const fs::path image = map_images / im.name;
    if (image.string().find(' ') != std::string::npos) {
      throw InputError::InFile(image.string(), "a path with a space cannot go into a whitespace-separated list");
    }
    reference += row(image, im.pose);
    cameras += camera_row(image, map.cameras.at(im.camera).camera);
  }
  for (const ExportQuery& q : queries) {
    if (q.image.string().find(' ') != std::string::npos) {
      throw InputError::InFile(q.image.string(), "a path with a space cannot go into a whitespace-separated list");
    }
    query += row(q.image, q.pose);
    cameras += camera_row(q.image, q.camera);
  }
  WriteFileAtomically(dir / "reference.txt", reference);
  WriteFileAtomically(dir / "query.txt", query);
  WriteFileAtomically(dir / "cameras.txt", cameras);
}

}  // namespace

void WritePoseList(const ReferenceMap& map, const fs::path& map_images, const std::vector<ExportQuery>& queries,
                   const fs::path& out) {
  ExportInto(out, [&](const fs::path& dir) { WritePoseListInto(map, map_images, queries, dir); });
}

std::map<std::string, Pose> ReadPoseList(const fs::path& list) {
  std::map<std::string, Pose> out;
  TextRecordReader r(list);
  while (r.Next()) {
    r.ExpectFields(8, "image_path qw qx qy qz x y z");
    const Eigen::Quaterniond q(r.Double(1, "qw"), r.Double(2, "qx"), r.Double(3, "qy"), r.Double(4, "qz"));
    const Eigen::Vector3d c(r.Double(5, "x"), r.Double(6, "y"), r.Double(7, "z"));
    out.emplace(std::string(r.Field(0)), Pose::FromCenter(q.normalized(), c));
  }
  return out;
}

}  // namespace proca
