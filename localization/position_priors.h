// Per-query position priors from a file (`proca localize --prior FILE`):
// where each query's camera roughly is, e.g. from the vehicle's GPS, so
// that its candidates are the reference images within a radius of it.
//
// One line per query: `name x y z [radius_m]` in the map's frame (metres),
// or with `wgs84` `name latitude longitude height [radius_m]` (degrees,
// metres above the ellipsoid), put into the map's frame through its ENU
// origin. Blank lines and '#' comments are skipped; names match by file
// name, so a folder in them does not matter.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "geometry/geodetic.h"
#include "localization/sequence_prior.h"

namespace proca {

// Priors by query file name; a line without a radius gets `radius_m`.
// Throws InputError "FILE:LINE: message" for a malformed line, a radius not
// above 0, a name given twice, or an empty file; with `wgs84`, for a map
// without an ENU origin (naming the file).
std::map<std::string, PositionPrior> ReadPositionPriors(const std::filesystem::path& path, double radius_m, bool wgs84,
                                                        const std::optional<GeodeticPoint>& enu_origin);

}  // namespace proca
