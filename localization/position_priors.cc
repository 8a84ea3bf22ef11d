#include "localization/position_priors.h"

#include "core/input_error.h"
#include "core/text_io.h"

namespace proca {

std::map<std::string, PositionPrior> ReadPositionPriors(const std::filesystem::path& path, double radius_m, bool wgs84,
                                                        const std::optional<GeodeticPoint>& enu_origin) {
  if (wgs84 && !enu_origin) {
    throw InputError::InFile(path.string(),
                             "WGS84 priors need a geo-referenced map (built from GPS, or with map --origin)");
  }
  const std::optional<LocalEnuFrame> frame = wgs84 ? std::optional<LocalEnuFrame>(*enu_origin) : std::nullopt;
  const std::string format = wgs84 ? "name latitude longitude height [radius_m]" : "name x y z [radius_m]";
  std::map<std::string, PositionPrior> priors;
  TextRecordReader r(path);
  while (r.Next()) {
    if (r.NumFields() != 4 && r.NumFields() != 5) r.ExpectFields(4, format);
    PositionPrior p;
    if (frame) {
      const double latitude = r.Double(1, "latitude"), longitude = r.Double(2, "longitude");
      if (latitude < -90 || latitude > 90 || longitude < -180 || longitude > 360) {
        r.Fail("latitude must be within [-90, 90] and longitude within [-180, 360] degrees");
      }
      p.centre = frame->ToEnu({latitude, longitude, r.Metres(3, "height")});
    } else {
      p.centre = {r.Metres(1, "x"), r.Metres(2, "y"), r.Metres(3, "z")};
    }
    p.radius_m = r.NumFields() == 5 ? r.Metres(4, "radius") : radius_m;
    if (!(p.radius_m > 0)) r.Fail("the radius must be above 0 m");
    p.last_fix = "file";
    const std::string name = std::filesystem::path(std::string(r.Field(0))).filename().string();
    if (!priors.emplace(name, p).second) r.Fail("a second prior for " + name);
  }
  if (priors.empty()) throw InputError::InFile(path.string(), "holds no prior (" + format + ")");
  return priors;
}

}  // namespace proca
