// A 3D view of maps and localized queries, as a page that opens offline
// from its folder: the maps' points, the reference cameras as frustums, and
// each query's frustum coloured by its error class, joined to its true pose
// by a line when the truth is known. three.js (Debian's libjs-three) is
// copied beside the page; the geometry is float32 buffers in view-data.js.
//
// Why a script and not a binary file beside the page: Chromium refuses
// fetch() of a local file under file://, so a page a user double-clicks
// can only load its data through a <script> tag.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "geometry/camera.h"
#include "geometry/pose.h"
#include "mapping/map_store.h"

namespace proca {

// The error classes the view colours by: within each of the benchmark's
// three thresholds, beyond them, a fallback (a pose the fine stage did not
// refine) and a pose without ground truth.
enum class ViewErrorClass { kFine = 0, kMedium = 1, kCoarse = 2, kBeyond = 3, kFallback = 4, kUnknown = 5 };

struct ViewQuery {
  std::string name;
  Pose estimate;                 // world to camera
  std::optional<Pose> truth;     // world to camera
  std::optional<Camera> camera;  // for the frustum's shape; else the map's first camera
  std::string status;            // the localize log's ("refined", "rig", "fallback", ...); empty: unknown
  int inliers = -1;              // -1: unknown
  std::string reference;         // the top-ranked reference image's name; empty: unknown
  std::filesystem::path image;   // the query image, for the panel; empty: none
  std::filesystem::path reference_image;
};

// One method's queries on one slice (a toggle of the page).
struct ViewQueryGroup {
  std::string method;
  std::string slice;  // the ViewMap's label it belongs with
  std::vector<ViewQuery> queries;
};

struct ViewMap {
  std::string label;  // e.g. "slice 4"
  const ReferenceMap* map = nullptr;
};

struct MapViewOptions {
  std::string title = "proca: the map and the localized queries";
  // Points drawn over all maps; above it each map is voxel-subsampled (one
  // point per voxel, the smallest voxel that holds the budget), each map
  // keeping its share of the points.
  std::size_t max_points = 200000;
  int thumbnail_width = 320;  // of the panel's images
};

// What the page draws when every toggle is on.
struct MapViewCounts {
  std::size_t points = 0, cameras = 0, queries = 0;
};

// The error class of a pose against its truth (kUnknown without one).
ViewErrorClass ClassifyViewQuery(const ViewQuery& query);

// Writes `dir` (index.html, view-data.js, three.min.js, OrbitControls.js,
// images/) whole: into DIR.partial, then renamed into place, replacing an
// earlier view there. Throws InputError when three.js is not installed,
// when `dir` exists and is not a view, or for a map without images.
MapViewCounts WriteMapView(const std::filesystem::path& dir, const std::vector<ViewMap>& maps,
                           const std::vector<ViewQueryGroup>& groups, const MapViewOptions& options = {});

// Where the view takes three.js from (libjs-three's folder).
std::filesystem::path ThreeJsFolder();

}  // namespace proca
