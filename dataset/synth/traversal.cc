#include "dataset/synth/traversal.h"

#include <algorithm>
#include <cmath>

#include "core/random.h"

namespace proca::synth {
namespace {

// Mounting of the CMU-like rig: cameras 2 m above the road, 45 degrees to
// either side of the driving direction, pitched 4 degrees down.
constexpr double kMountHeight = 2.0;
constexpr double kMountYawDeg = 45;
constexpr double kMountPitchDeg = 4;

Pose MountPose(double yaw_deg, double lateral) {
  const double yaw = yaw_deg * M_PI / 180, pitch = kMountPitchDeg * M_PI / 180;
  const Eigen::Vector3d z(std::cos(yaw) * std::cos(pitch), std::sin(yaw) * std::cos(pitch), -std::sin(pitch));
  const Eigen::Vector3d x(std::sin(yaw), -std::cos(yaw), 0);
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.row(0) = x.transpose();
  r.row(1) = y.transpose();
  r.row(2) = z.transpose();
  const Eigen::Vector3d centre(0.5, lateral, kMountHeight);
  return Pose(r, -(r * centre));
}

}  // namespace

CameraRig CameraRig::Cmu(int width, int height) {
  const double sx = width / 1024.0, sy = height / 768.0;
  CameraRig rig{{Camera(CameraModel::kPinhole, width, height,
                        {868.99 * sx, 866.06 * sy, 525.94 * sx, 420.04 * sy}),
                 Camera(CameraModel::kPinhole, width, height,
                        {873.38 * sx, 876.49 * sy, 529.32 * sx, 397.27 * sy})},
                {MountPose(kMountYawDeg, 0.35), MountPose(-kMountYawDeg, -0.35)}};
  return rig;
}

Drive Drive::Make(const Condition& condition, std::uint64_t seed, bool reference) {
  Rng rng(seed, 40 + static_cast<std::uint64_t>(condition.domain));
  Drive d;
  d.condition = &condition;
  d.seed = rng.Next();
  d.look = LookOf(condition, static_cast<unsigned>(d.seed));
  d.speed_mps = rng.Uniform(6.5, 11);
  // Lateral offset within +-1.5 m of the lane centre, never beyond it.
  d.lateral_amp = rng.Uniform(0.1, 0.3);
  d.lateral_base = reference ? rng.Uniform(-0.3, 0.3) : rng.Uniform(-1.5 + d.lateral_amp, 1.5 - d.lateral_amp);
  d.lateral_wavelength = rng.Uniform(40, 90);
  d.lateral_phase = rng.Uniform(0, 2 * M_PI);
  // Heading noise up to 3 degrees in total.
  const double total = rng.Uniform(1.5, 3.0) * M_PI / 180;
  const double split = rng.Uniform(0.4, 0.7);
  d.heading_amp_rad[0] = total * split;
  d.heading_amp_rad[1] = total * (1 - split);
  for (int k = 0; k < 2; ++k) {
    d.heading_wavelength[k] = rng.Uniform(25, 90);
    d.heading_phase[k] = rng.Uniform(0, 2 * M_PI);
  }
  d.start_us = d.look.start_time_s * 1000000LL + rng.Int(0, 999999);
  return d;
}

double Drive::Lateral(double s) const {
  return -kLaneWidth / 2 + lateral_base +
         lateral_amp * std::sin(2 * M_PI * s / lateral_wavelength + lateral_phase);
}

Pose Drive::RigPose(const Route& route, double s) const {
  const Eigen::Vector2d p = route.Offset(s, Lateral(s));
  double heading = route.Heading(s);
  for (int k = 0; k < 2; ++k) {
    heading += heading_amp_rad[k] * std::sin(2 * M_PI * s / heading_wavelength[k] + heading_phase[k]);
  }
  Eigen::Matrix3d r;  // rows: rig axes in world coordinates
  r.row(0) << std::cos(heading), std::sin(heading), 0;
  r.row(1) << -std::sin(heading), std::cos(heading), 0;
  r.row(2) << 0, 0, 1;
  const Eigen::Vector3d centre(p.x(), p.y(), 0.0);
  return Pose(r, -(r * centre));
}

long long Drive::TimestampUs(double s) const {
  return start_us + static_cast<long long>(std::llround(s / speed_mps * 1e6));
}

SceneObject MakeOccluder(const World& world, OccluderKind kind, int colour, const Eigen::Vector3f& base,
                         float yaw) {
  const OccluderMaterials& m = world.occluders;
  const int body = m.body[static_cast<std::size_t>(colour) % m.body.size()];
  SceneObject obj;
  obj.role = ObjectRole::kOccluder;
  Mesh local;
  const auto box = [&](float x, float y, float z, float hl, float hw, float h, int front, int side, int top) {
    const int faces[6] = {front, front, side, side, top, -1};
    local.AddBox(Eigen::Vector3f(x, y, z), 0, hl, hw, h, faces);
  };
  const auto wheels = [&](float hl, float hw, float r) {
    for (float sx : {-1.0f, 1.0f}) {
      for (float sy : {-1.0f, 1.0f}) box(sx * (hl - 0.8f), sy * (hw - 0.15f), 0, r, 0.14f, 2 * r, m.tyre, m.tyre, m.tyre);
    }
  };
  switch (kind) {
    case OccluderKind::kCar:
      box(0, 0, 0.3f, 2.2f, 0.88f, 0.75f, body, body, body);
      box(-0.2f, 0, 1.05f, 1.2f, 0.8f, 0.55f, m.glass, m.glass, body);
      box(2.2f, 0.6f, 0.65f, 0.02f, 0.15f, 0.12f, m.light, m.light, m.light);
      box(2.2f, -0.6f, 0.65f, 0.02f, 0.15f, 0.12f, m.light, m.light, m.light);
      wheels(2.2f, 0.88f, 0.32f);
      break;
    case OccluderKind::kVan:
      box(0, 0, 0.35f, 2.5f, 1.0f, 1.9f, body, body, body);
      box(2.3f, 0, 1.35f, 0.22f, 0.98f, 0.6f, m.glass, m.glass, body);
      wheels(2.5f, 1.0f, 0.35f);
      break;
    case OccluderKind::kBus:
      box(0, 0, 0.35f, 6.0f, 1.25f, 2.9f, body, body, body);
      box(0, 0, 1.3f, 6.02f, 1.27f, 1.1f, m.glass, m.glass, -1);
      wheels(6.0f, 1.25f, 0.5f);
      break;
    case OccluderKind::kTruck:
      box(3.4f, 0, 0.4f, 1.1f, 1.2f, 2.4f, body, body, body);
      box(3.9f, 0, 1.6f, 0.62f, 1.22f, 0.8f, m.glass, m.glass, -1);
      box(-1.2f, 0, 0.5f, 3.4f, 1.25f, 3.2f, m.body[(static_cast<std::size_t>(colour) + 3) % m.body.size()],
          m.body[(static_cast<std::size_t>(colour) + 3) % m.body.size()], body);
      wheels(4.4f, 1.2f, 0.5f);
      break;
    case OccluderKind::kPedestrian: {
      const int cloth = m.clothes[static_cast<std::size_t>(colour) % m.clothes.size()];
      box(0, 0.1f, 0, 0.12f, 0.09f, 0.85f, cloth, cloth, cloth);
      box(0, -0.1f, 0, 0.12f, 0.09f, 0.85f, cloth, cloth, cloth);
      box(0, 0, 0.85f, 0.15f, 0.24f, 0.65f, cloth, cloth, cloth);
      box(0, 0, 1.52f, 0.11f, 0.1f, 0.24f, cloth, cloth, cloth);
      break;
    }
  }
  const Eigen::Affine3f tf = Eigen::Translation3f(base) * Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ());
  obj.mesh.Append(local, tf);
  obj.bounds = obj.mesh.Bounds();
  return obj;
}

namespace {

double HalfWidth(OccluderKind kind) {
  switch (kind) {
    case OccluderKind::kCar:
      return 0.88;
    case OccluderKind::kVan:
      return 1.0;
    case OccluderKind::kBus:
    case OccluderKind::kTruck:
      return 1.25;
    case OccluderKind::kPedestrian:
      return 0.25;
  }
  return 1.0;
}

Eigen::Vector3f Ground(const Route& route, double s, double lateral, float z) {
  const Eigen::Vector2d p = route.Offset(s, lateral);
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), z};
}

}  // namespace

Traffic MakeTraffic(const World& world, const Section& sec, const Drive& drive, bool reference,
                    std::uint64_t seed) {
  Rng rng(seed, 50 + static_cast<std::uint64_t>(sec.slice));
  Traffic t;
  const double a = sec.s0 - 30, b = sec.s1 + 30;
  const double density = reference ? 0.5 : 1.0;
  const double park_p =
      density * (sec.area == Area::kUrban ? 0.32 : (sec.area == Area::kSuburban ? 0.16 : 0.07));
  // How far left the drive's left camera (rig y = +0.35 m) comes.
  double ego_left = -1e9;
  for (double s = a; s <= b; s += 1.0) ego_left = std::max(ego_left, drive.Lateral(s) + 0.35);
  constexpr double kParkedClearance = 1.0, kPassingClearance = 1.5;
  for (float side : {1.0f, -1.0f}) {
    for (double s = a; s < b; s += 6.0) {
      if (!rng.Chance(park_p)) continue;
      const OccluderKind kind = rng.Chance(0.75) ? OccluderKind::kCar : OccluderKind::kVan;
      const double sc = s + rng.Uniform(-0.6, 0.6);
      const float yaw = static_cast<float>(world.route.Heading(sc) + (side > 0 ? M_PI : 0.0) + rng.Uniform(-0.04, 0.04));
      const double half_w = HalfWidth(kind);
      const double lat = side * (kRoadHalfWidth - half_w - rng.Uniform(0.1, 0.3));  // at the kerb
      const int colour = rng.Int(0, 9);
      const double camera = side > 0 ? drive.Lateral(sc) + 0.35 : drive.Lateral(sc) - 0.35;
      if (std::abs(lat) - half_w - std::abs(camera) < kParkedClearance) continue;
      t.parked.push_back(MakeOccluder(world, kind, colour, Ground(world.route, sc, lat, 0), yaw));
    }
  }
  // Oncoming traffic in the left lane, kept clear of the drive; its times
  // are relative to the drive.
  const int n_moving = static_cast<int>(density * (b - a) / 40);
  for (int k = 0; k < n_moving; ++k) {
    const double r = rng.Unit();
    const OccluderKind kind = r < 0.6 ? OccluderKind::kCar
                              : r < 0.8 ? OccluderKind::kVan
                              : r < 0.9 ? OccluderKind::kBus : OccluderKind::kTruck;
    const double speed = -rng.Uniform(7, 12);
    const int colour = rng.Int(0, 9);
    const double s_start = rng.Uniform(a, b + 2 * (b - a));
    const double half_w = HalfWidth(kind);
    double lat = kLaneWidth / 2 + rng.Uniform(-0.2, 0.2);
    lat = std::max(lat, ego_left + kPassingClearance + half_w);
    if (lat + half_w > kLaneWidth - 0.05) continue;  // no room to pass safely
    t.moving.push_back({kind, colour, lat, s_start, speed});
  }
  // Pedestrians on the sidewalks.
  const double ped_per_m =
      density * (sec.area == Area::kUrban ? 0.05 : (sec.area == Area::kSuburban ? 0.015 : 0.025));
  for (float side : {1.0f, -1.0f}) {
    const int n = static_cast<int>((b - a) * ped_per_m);
    for (int k = 0; k < n; ++k) {
      t.moving.push_back({OccluderKind::kPedestrian, rng.Int(0, 7),
                          side * (kRoadHalfWidth + rng.Uniform(0.8, sec.area == Area::kUrban ? 3.2 : 1.8)),
                          rng.Uniform(a, b), (rng.Chance(0.5) ? 1 : -1) * rng.Uniform(0.8, 1.6)});
    }
  }
  return t;
}

std::vector<SceneObject> MovingAt(const World& world, const Traffic& traffic, double t, double near_s,
                                  double radius) {
  std::vector<SceneObject> out;
  for (const MovingOccluder& m : traffic.moving) {
    const double s = m.s_start + m.speed * t;
    if (std::abs(s - near_s) > radius || s < 0 || s > world.route.length()) continue;
    const float z = m.kind == OccluderKind::kPedestrian ? kKerbHeight : 0.0f;
    const float yaw = static_cast<float>(world.route.Heading(s) + (m.speed < 0 ? M_PI : 0.0));
    out.push_back(MakeOccluder(world, m.kind, m.colour, Ground(world.route, s, m.lateral, z), yaw));
    out.back().casts_shadow = false;
  }
  return out;
}

}  // namespace proca::synth
