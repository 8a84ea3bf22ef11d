#include "mapping/map_input.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

#include "core/input_error.h"
#include "core/text_io.h"
#include "dataset/camera_list_io.h"
#include "dataset/cmu_dataset.h"
#include "dataset/image_header.h"
#include "dataset/nvm_model_io.h"
#include "mapping/colmap_model.h"

namespace fs = std::filesystem;

namespace proca {
namespace {

bool IsImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png";
}

// The images below `image_dir` by file name, each as its path relative to
// the folder: lists that name bare files (or paths of another machine)
// find them.
std::map<std::string, std::string> ImagesByFileName(const fs::path& image_dir) {
  std::error_code ec;
  if (!fs::is_directory(image_dir, ec)) throw InputError::InFile(image_dir.string(), "image folder does not exist");
  std::map<std::string, std::string> by_name;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(image_dir)) {
    if (e.is_regular_file() && IsImageFile(e.path())) {
      by_name.emplace(e.path().filename().string(), fs::relative(e.path(), image_dir).string());
    }
  }
  return by_name;
}

// The cameras of an intrinsics list (`key MODEL W H params`) into `in`.
std::vector<NamedCamera> AddListedCameras(const fs::path& intrinsics, MapInput* in) {
  std::vector<NamedCamera> cameras = ReadCameraList(intrinsics);
  if (cameras.empty()) throw InputError::InFile(intrinsics.string(), "no cameras listed");
  for (const NamedCamera& c : cameras) in->cameras.emplace(c.name, c.camera);
  return cameras;
}

// The key of image `name`'s camera among `cameras` (one for all, or CMU
// camera ids from the names); `fail` reports a name without an id.
template <typename Fail>
std::string ListedCameraOf(const std::vector<NamedCamera>& cameras, const fs::path& intrinsics,
                           const std::string& name, const Fail& fail) {
  if (cameras.size() == 1) return cameras.front().name;
  try {
    return CameraIdOfImage(name);
  } catch (const InputError& e) {
    fail(std::string(e.what()) + " (with several cameras in " + intrinsics.string() +
         ", the camera id comes from CMU-style names)");
  }
  return {};
}

// The camera VisualSfM assumes for an NVM image: its focal length (or the
// header's FixedK) and the principal point at the image centre.
std::string AddNvmCamera(const NvmModel& model, const NvmCamera& c, const fs::path& nvm, const fs::path& image,
                         MapInput* in) {
  if (c.radial != 0) {
    throw InputError::InFile(nvm.string(), "image '" + c.name + "' has radial distortion " + FormatDouble(c.radial) +
                                               "; VisualSfM's model is not COLMAP's: give --intrinsics");
  }
  // The header is enough here; CheckMapInputImages reads every image whole afterwards.
  const std::optional<ImageSize> size = ReadImageSize(image);
  if (!size) throw InputError::InFile(image.string(), "not a readable JPEG or PNG image");
  const std::string dims = std::to_string(size->width) + "x" + std::to_string(size->height);
  if (model.fixed_k) {
    const std::array<double, 4>& k = *model.fixed_k;  // fx cx fy cy
    in->cameras.emplace("fixed-k-" + dims, Camera(CameraModel::kPinhole, size->width, size->height,
                                                  {k[0], k[2], k[1], k[3]}));
    return "fixed-k-" + dims;
  }
  const std::string key = "f" + FormatDouble(c.focal_px) + "-" + dims;
  in->cameras.emplace(key, Camera(CameraModel::kSimplePinhole, size->width, size->height,
                                  {c.focal_px, 0.5 * size->width, 0.5 * size->height}));
  return key;
}

}  // namespace

void CheckMapInputImages(const MapInput& input) {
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
  CheckMapInputImages(in);
  return in;
}

MapInput MapInputFromColmapModel(const fs::path& image_dir, const fs::path& model_dir) {
  const ColmapModel model = ReadColmapModel(model_dir);
  MapInput in;
  in.image_dir = image_dir;
  for (const auto& [id, cam] : model.cameras) in.cameras.emplace(std::to_string(id), cam);
  for (const auto& [id, im] : model.images) in.images.push_back({im.name, std::to_string(im.camera_id), im.pose});
  CheckMapInputImages(in);
  return in;
}

MapInput MapInputFromNvm(const fs::path& image_dir, const fs::path& nvm, const fs::path& intrinsics) {
  const NvmModel model = ReadNvmModel(nvm);
  MapInput in;
  in.image_dir = image_dir;
  std::vector<NamedCamera> cameras;
  if (!intrinsics.empty()) cameras = AddListedCameras(intrinsics, &in);
  const std::map<std::string, std::string> by_file_name = ImagesByFileName(image_dir);
  std::set<std::string> seen;
  std::error_code ec;
  for (const NvmCamera& c : model.cameras) {
    std::string name = c.name;
    std::replace(name.begin(), name.end(), '\\', '/');
    // An absolute name is another machine's path (or outside the folder): found by file name.
    if (fs::path(name).is_absolute() || !fs::is_regular_file(image_dir / name, ec)) {
      const auto it = by_file_name.find(fs::path(name).filename().string());
      if (it == by_file_name.end()) {
        throw InputError::InFile(nvm.string(), "no image '" + c.name + "' in " + image_dir.string());
      }
      name = it->second;
    }
    if (!seen.insert(name).second) throw InputError::InFile(nvm.string(), "image '" + name + "' listed twice");
    const std::string camera =
        cameras.empty() ? AddNvmCamera(model, c, nvm, image_dir / name, &in)
                        : ListedCameraOf(cameras, intrinsics, name,
                                         [&](const std::string& why) { throw InputError::InFile(nvm.string(), why); });
    in.images.push_back({name, camera, c.pose});
  }
  CheckMapInputImages(in);
  return in;
}

MapInput MapInputFromGps(const fs::path& image_dir, const fs::path& gps_file, const fs::path& intrinsics) {
  MapInput in;
  in.image_dir = image_dir;
  const std::vector<NamedCamera> cameras = AddListedCameras(intrinsics, &in);
  const std::map<std::string, std::string> by_basename = ImagesByFileName(image_dir);
  std::error_code ec;
  TextRecordReader r(gps_file);
  std::optional<LocalEnuFrame> enu;
  std::set<std::string> seen;
  while (r.Next()) {
    r.ExpectFields(4, "name latitude longitude altitude");
    GeodeticPoint g{r.Double(1, "latitude"), r.Double(2, "longitude"), r.Metres(3, "altitude")};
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
    const std::string camera =
        ListedCameraOf(cameras, intrinsics, name, [&](const std::string& why) { r.Fail(why); });
    in.images.push_back({name, camera, Pose(), enu->ToEnu(g)});
  }
  if (in.images.size() < 3) {
    throw InputError::InFile(gps_file.string(), "needs at least 3 GPS positions to align a model, got " +
                                                    std::to_string(in.images.size()));
  }
  CheckMapInputImages(in);
  return in;
}

}  // namespace proca
