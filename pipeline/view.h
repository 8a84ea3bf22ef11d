// The 3D view of maps and localized queries (`proca view`, and the demo's
// report/view/): reads maps, submissions, their localize logs and the
// ground truth, and writes the page (eval/map_view.h).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "eval/map_view.h"

namespace proca {

struct ViewRun {
  std::string label;               // the method's name on the page
  std::filesystem::path poses;     // a submission; its log POSES.jsonl is read when present
};

struct ViewSlice {
  std::filesystem::path map;       // folder or map.proca
  int slice = -1;                  // of --dataset; -1: none (no truth, no images)
  std::vector<ViewRun> runs;
};

struct ViewOptions {
  std::filesystem::path dataset;   // empty: no ground truth and no images
  std::vector<ViewSlice> slices;
  MapViewOptions view;
  std::filesystem::path out;
};

MapViewCounts WriteView(const ViewOptions& options);

}  // namespace proca
