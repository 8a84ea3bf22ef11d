// Drives through the world: the camera rig (c0 forward-left, c1
// forward-right), one drive per condition with its own lateral offset,
// speed and heading noise, and the dynamic occluders (parked and moving
// vehicles, pedestrians) that differ from drive to drive.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dataset/synth/conditions.h"
#include "dataset/synth/world.h"
#include "geometry/camera.h"
#include "geometry/pose.h"

namespace proca::synth {

struct CameraRig {
  Camera cameras[2];
  Pose rig_to_camera[2];  // rig frame: x forward, y left, z up
  // CMU-Seasons' PINHOLE c0/c1 intrinsics scaled to width x height.
  static CameraRig Cmu(int width, int height);
};

// One drive under one condition: continuous over the whole route, so frame
// times and offsets are consistent between slices.
struct Drive {
  const Condition* condition = nullptr;
  Look look;
  double speed_mps = 9;
  double lateral_base = 0;     // metres right of the lane centre is negative
  double lateral_amp = 0, lateral_wavelength = 60, lateral_phase = 0;
  double heading_amp_rad[2] = {0, 0}, heading_wavelength[2] = {50, 90}, heading_phase[2] = {0, 0};
  long long start_us = 0;
  std::uint64_t seed = 0;

  static Drive Make(const Condition& condition, std::uint64_t seed, bool reference);
  // Rig pose (world to rig) at arc length s, and the time it is there.
  Pose RigPose(const Route& route, double s) const;
  long long TimestampUs(double s) const;
  double Lateral(double s) const;
};

enum class OccluderKind { kCar, kVan, kBus, kTruck, kPedestrian };

struct MovingOccluder {
  OccluderKind kind;
  int colour;
  double lateral;
  double s_start;  // position at the drive's time 0 over the section
  double speed;    // along s; negative = oncoming
};

// Traffic around one section during one drive.
struct Traffic {
  std::vector<SceneObject> parked;  // static during the drive; cast shadows
  std::vector<MovingOccluder> moving;
};

// Vehicles that would come closer than a safe clearance to this drive's
// cameras are left out (a real driver would not pass that close); the
// reference drive sees lighter traffic, as a mapping run would be planned.
Traffic MakeTraffic(const World& world, const Section& section, const Drive& drive, bool reference,
                    std::uint64_t seed);
// A posed occluder mesh as a scene object.
SceneObject MakeOccluder(const World& world, OccluderKind kind, int colour, const Eigen::Vector3f& base,
                         float yaw);
// The moving occluders at time t (seconds since the drive passed s0),
// within `radius` metres of arc length `near_s`.
std::vector<SceneObject> MovingAt(const World& world, const Traffic& traffic, double t, double near_s,
                                  double radius);

}  // namespace proca::synth
