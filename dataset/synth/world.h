// The synthetic world: a route through urban, suburban and park sections
// with road, kerbs, sidewalks, buildings, houses, fences, hedges, trees and
// street furniture, all textured. Fixed by the seed.
#pragma once

#include <cstdint>
#include <vector>

#include "dataset/cmu_dataset.h"
#include "dataset/synth/route.h"
#include "dataset/synth/scene.h"

namespace proca::synth {

// Cross-section of the road (metres from the centre line; driving on the right).
inline constexpr float kLaneWidth = 3.4f;
inline constexpr float kParkingWidth = 2.3f;
inline constexpr float kRoadHalfWidth = kLaneWidth + kParkingWidth;  // kerb line
inline constexpr float kKerbHeight = 0.15f;

struct Section {
  Area area = Area::kUrban;
  int slice = 0;          // CMU slice number; 0 for the training section
  double length_m = 100;  // requested
  double s0 = 0, s1 = 0;  // arc-length range, set by BuildWorld
};

// Materials of the dynamic objects, shared by every traversal.
struct OccluderMaterials {
  std::vector<int> body;  // one per paint colour
  int glass = -1, tyre = -1, light = -1;
  std::vector<int> clothes;
};

struct World {
  Route route;
  std::vector<Section> sections;
  Scene scene;
  OccluderMaterials occluders;
  Eigen::AlignedBox3f SectionBounds(const Section& section, float margin) const;
};

// `density` is texels per metre for facades and ground; `threads` paints
// textures in parallel (the result does not depend on it).
World BuildWorld(std::vector<Section> sections, std::uint64_t seed, float density, int threads);

}  // namespace proca::synth
