#include "dataset/nvm_model_io.h"

#include <cstdint>
#include <set>

#include "core/input_error.h"
#include "core/text_io.h"

namespace proca {

NvmModel ReadNvmModel(const std::filesystem::path& path) {
  TextRecordReader r(path);
  if (!r.Next()) throw InputError::InFile(path.string(), "empty file, not an NVM model");
  const std::string header(r.Field(0));
  if (header == "NVM_V3_R9T") r.Fail("NVM_V3_R9T (rotation matrices) is not read; convert the model to NVM_V3");
  if (header != "NVM_V3") r.Fail("not an NVM_V3 model (the first line is '" + header + "')");
  NvmModel model;
  if (r.NumFields() > 1) {
    if (r.Field(1) != "FixedK" || r.NumFields() < 6) r.Fail("expected 'NVM_V3' or 'NVM_V3 FixedK fx cx fy cy r'");
    model.fixed_k = std::array<double, 4>{r.Double(2, "fx"), r.Double(3, "cx"), r.Double(4, "fy"), r.Double(5, "cy")};
    if (!((*model.fixed_k)[0] > 0) || !((*model.fixed_k)[2] > 0)) r.Fail("FixedK focal lengths must be positive");
  }
  if (!r.Next()) throw InputError::InFile(path.string(), "no camera count after the header");
  r.ExpectFields(1, "the number of cameras");
  const std::int64_t count = r.Int(0, "number of cameras");
  if (count < 1) r.Fail("the model has no cameras");
  std::set<std::string> seen;
  for (std::int64_t i = 0; i < count; ++i) {
    if (!r.Next()) {
      throw InputError::InFile(path.string(), "ends after " + std::to_string(i) + " of " + std::to_string(count) +
                                                  " camera lines");
    }
    r.ExpectFields(11, "name focal qw qx qy qz cx cy cz radial 0");
    NvmCamera c;
    c.name = std::string(r.Field(0));
    c.focal_px = r.Double(1, "focal length");
    if (!(c.focal_px > 0)) r.Fail("focal length must be positive");
    const Eigen::Quaterniond q(r.Double(2, "qw"), r.Double(3, "qx"), r.Double(4, "qy"), r.Double(5, "qz"));
    if (!(q.norm() > 1e-12)) r.Fail("zero quaternion");
    c.pose = Pose::FromCenter(q, Eigen::Vector3d(r.Double(6, "cx"), r.Double(7, "cy"), r.Double(8, "cz")));
    c.radial = r.Double(9, "radial distortion");
    if (!seen.insert(c.name).second) r.Fail("image '" + c.name + "' listed twice");
    model.cameras.push_back(std::move(c));
  }
  return model;
}

}  // namespace proca
