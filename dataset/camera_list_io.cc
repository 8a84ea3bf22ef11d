#include "dataset/camera_list_io.h"

#include <optional>
#include <sstream>
#include <unordered_set>

#include "core/input_error.h"
#include "core/text_io.h"

namespace proca {
namespace {
constexpr const char* kFormat = "name MODEL WIDTH HEIGHT params...";
}  // namespace

Camera ParseCameraFields(const TextRecordReader& reader) {
  reader.ExpectAtLeastFields(4, kFormat);
  CameraModel model = CameraModel::kPinhole;
  try {
    model = CameraModelFromName(reader.Field(1));
  } catch (const InputError& e) {
    reader.Fail(e.what());
  }
  const std::size_t num_params = CameraModelNumParams(model);
  if (reader.NumFields() != 4 + num_params) {
    reader.Fail(std::string(CameraModelName(model)) + " takes " + std::to_string(num_params) +
                " parameters (" + std::string(CameraModelParamNames(model)) + "), got " +
                std::to_string(reader.NumFields() - 4));
  }
  const std::int64_t width = reader.Int(2, "width");
  const std::int64_t height = reader.Int(3, "height");
  if (width <= 0 || height <= 0 || width > 1000000 || height > 1000000) {
    reader.Fail("image size " + std::to_string(width) + "x" + std::to_string(height) + " is not valid");
  }
  std::vector<double> params;
  for (std::size_t i = 0; i < num_params; ++i) {
    params.push_back(reader.Double(4 + i, "camera parameter"));
  }
  std::optional<Camera> camera;
  try {
    camera.emplace(model, static_cast<int>(width), static_cast<int>(height), std::move(params));
  } catch (const InputError& e) {
    reader.Fail(e.what());
  }
  const std::string problem = DistortionProblem(*camera);
  if (!problem.empty()) reader.Fail(problem);
  return *camera;
}

std::vector<NamedCamera> ReadCameraList(const std::filesystem::path& path) {
  TextRecordReader reader(path);
  std::vector<NamedCamera> cameras;
  std::unordered_set<std::string> seen;
  while (reader.Next()) {
    Camera camera = ParseCameraFields(reader);
    std::string name(reader.Field(0));
    if (!IsValidUtf8(name)) reader.Fail("the name is not valid UTF-8");
    if (!seen.insert(name).second) reader.Fail("'" + name + "' listed twice");
    cameras.push_back({std::move(name), std::move(camera)});
  }
  return cameras;
}

void WriteCameraList(const std::filesystem::path& path, const std::vector<NamedCamera>& cameras,
                     const std::string& header_comment) {
  std::ostringstream out;
  if (!header_comment.empty()) {
    std::istringstream lines(header_comment);
    for (std::string line; std::getline(lines, line);) out << "# " << line << '\n';
  }
  for (const NamedCamera& c : cameras) {
    if (c.name.empty() || c.name.find_first_of(" \t\r\n") != std::string::npos) {
      throw InputError::InFile(path.string(),
                               "name '" + c.name + "' is empty or contains whitespace");
    }
    out << c.name << ' ' << CameraModelName(c.camera.model()) << ' ' << c.camera.width() << ' '
        << c.camera.height();
    for (double p : c.camera.params()) out << ' ' << FormatDouble(p);
    out << '\n';
  }
  WriteFileAtomically(path, out.str());
}

std::map<std::string, Camera> ReadIntrinsics(const std::filesystem::path& path) {
  std::map<std::string, Camera> out;
  for (NamedCamera& c : ReadCameraList(path)) out.emplace(std::move(c.name), std::move(c.camera));
  if (out.empty()) throw InputError::InFile(path.string(), "no cameras listed");
  return out;
}

}  // namespace proca
