#include "dataset/synth/rasterizer.h"

#include <gtest/gtest.h>

#include "dataset/pose_list_io.h"
#include "dataset/synth/conditions.h"
#include "dataset/synth/traversal.h"
#include "dataset/synth/world.h"
#include "support/temp_dir.h"

namespace proca::synth {
namespace {

// Unprojects every drawn pixel centre with proca::Camera and the pose, at
// the depth the rasterizer stored, and measures how far the point is from
// the plane of the triangle the rasterizer says it saw. With the ground-truth
// pose and COLMAP's pixel convention this is zero up to float precision.
struct PlaneAgreement {
  std::size_t pixels = 0, on_plane = 0;
};

PlaneAgreement ComparePlanes(const std::vector<const SceneObject*>& draw, const Camera& camera,
                             const Pose& pose, const VisibilityBuffer& vis) {
  PlaneAgreement a;
  const Eigen::Vector3d centre = pose.Center();
  const Eigen::Matrix3d cam_to_world = pose.Rotation().transpose();
  for (int y = 0; y < vis.height; ++y) {
    for (int x = 0; x < vis.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * vis.width + x;
      if (vis.object[i] == kNoObject) continue;
      const auto n = camera.ImageToNormalized({x + 0.5, y + 0.5});
      const Eigen::Vector3d world = centre + cam_to_world * (Eigen::Vector3d(n->x(), n->y(), 1) * vis.depth[i]);
      const Triangle& t = draw[vis.object[i]]->mesh.triangles[vis.triangle[i]];
      const auto& p = draw[vis.object[i]]->mesh.positions;
      const Eigen::Vector3d p0 = p[t.v[0]].cast<double>(), p1 = p[t.v[1]].cast<double>(),
                            p2 = p[t.v[2]].cast<double>();
      const Eigen::Vector3d normal = (p1 - p0).cross(p2 - p0).normalized();
      ++a.pixels;
      a.on_plane += std::abs(normal.dot(world - p0)) < 2e-3 + 1e-4 * vis.depth[i];
    }
  }
  return a;
}

// Projects mesh vertices with the pose: none may land where the depth buffer
// shows something farther away all around it (it would have hidden that).
std::size_t VerticesSeenThrough(const World& world, const Camera& camera, const Pose& pose,
                                const VisibilityBuffer& vis, std::size_t* in_view) {
  std::size_t through = 0;
  *in_view = 0;
  for (const SceneObject& obj : world.scene.objects) {
    for (const Eigen::Vector3f& v : obj.mesh.positions) {
      const Eigen::Vector3d x = pose.Transform(v.cast<double>());
      const auto px = camera.Project(x);
      if (!px || x.z() < 1.0 || px->x() < 2 || px->y() < 2 || px->x() > camera.width() - 3 ||
          px->y() > camera.height() - 3) {
        continue;
      }
      ++*in_view;
      const int cx = static_cast<int>(px->x()), cy = static_cast<int>(px->y());
      bool all_farther = true;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const double d = vis.depth[static_cast<std::size_t>(cy + dy) * vis.width + (cx + dx)];
          all_farther &= d > x.z() * 1.02 + 0.02;
        }
      }
      through += all_farther;
    }
  }
  return through;
}

TEST(RasterizerTest, GroundTruthPoseAgreesWithTheDepthBuffer) {
  const World world = BuildWorld({{Area::kUrban, 3, 30}}, 11, 16.0f, 2);
  const CameraRig rig = CameraRig::Cmu(256, 192);
  const Drive drive = Drive::Make(AllConditions()[0], 11, true);
  const Section& sec = world.sections.front();
  std::vector<const SceneObject*> draw;
  for (const SceneObject& o : world.scene.objects) draw.push_back(&o);
  for (int cam = 0; cam < 2; ++cam) {
    // The pose as a user gets it: written to and read from a CMU pose file.
    testing::TempDir dir;
    const Pose written = rig.rig_to_camera[cam] * drive.RigPose(world.route, sec.s0 + 15);
    WriteCmuPoses(dir / "gt.txt", {{"img.jpg", written}});
    const Pose pose = ReadCmuPoses(dir / "gt.txt")[0].pose;
    VisibilityBuffer vis;
    RasterizeVisibility(RenderCamera::FromPose(pose, rig.cameras[cam]), draw, &vis);

    const PlaneAgreement good = ComparePlanes(draw, rig.cameras[cam], pose, vis);
    ASSERT_GT(good.pixels, 256u * 192u / 2) << "camera " << cam;
    EXPECT_GT(static_cast<double>(good.on_plane) / good.pixels, 0.999) << "camera " << cam;
    std::size_t in_view = 0;
    const std::size_t through = VerticesSeenThrough(world, rig.cameras[cam], pose, vis, &in_view);
    ASSERT_GT(in_view, 200u);
    EXPECT_LE(through, in_view / 200) << "camera " << cam;

    // A pose 5 cm off, or the pixel centre at 0 instead of 0.5, disagrees:
    // the check can fail.
    const Pose shifted = Pose::FromCenter(pose.Quaternion(), pose.Center() + Eigen::Vector3d(0.05, 0.05, 0.05));
    EXPECT_LT(static_cast<double>(ComparePlanes(draw, rig.cameras[cam], shifted, vis).on_plane) / good.pixels, 0.5);
    std::vector<double> p = rig.cameras[cam].params();
    p[2] += 0.5;
    p[3] += 0.5;
    const Camera off_by_half(CameraModel::kPinhole, 256, 192, p);
    EXPECT_LT(static_cast<double>(ComparePlanes(draw, off_by_half, pose, vis).on_plane) / good.pixels, 0.9);
  }
}

TEST(RasterizerTest, NearerTriangleWins) {
  // Two squares facing the camera at 5 m and 10 m, the nearer one smaller.
  SceneObject far_obj, near_obj;
  far_obj.mesh.AddQuad({-4, -4, 10}, {4, -4, 10}, {4, 4, 10}, {-4, 4, 10}, {0, 0}, {1, 0}, {1, 1}, {0, 1}, 0);
  near_obj.mesh.AddQuad({-1, -1, 5}, {1, -1, 5}, {1, 1, 5}, {-1, 1, 5}, {0, 0}, {1, 0}, {1, 1}, {0, 1}, 0);
  far_obj.bounds = far_obj.mesh.Bounds();
  near_obj.bounds = near_obj.mesh.Bounds();
  RenderCamera cam;
  cam.fx = cam.fy = 100;
  cam.cx = 50;
  cam.cy = 50;
  cam.width = cam.height = 100;
  VisibilityBuffer vis;
  // Draw order must not matter.
  for (const auto& order : {std::vector<const SceneObject*>{&far_obj, &near_obj},
                            std::vector<const SceneObject*>{&near_obj, &far_obj}}) {
    RasterizeVisibility(cam, order, &vis);
    EXPECT_NEAR(vis.depth[50 * 100 + 50], 5.0, 1e-4);
    EXPECT_EQ(order[vis.object[50 * 100 + 50]], &near_obj);
    EXPECT_NEAR(vis.depth[50 * 100 + 85], 10.0, 1e-4);  // beside the near square
    EXPECT_EQ(order[vis.object[50 * 100 + 85]], &far_obj);
  }
  // Outside both: nothing drawn. The near square spans pixels 30..69.
  EXPECT_EQ(vis.object[0], kNoObject);
  EXPECT_EQ(vis.object[50 * 100 + 69], vis.object[50 * 100 + 50]);
  EXPECT_NE(vis.object[50 * 100 + 70], vis.object[50 * 100 + 50]);
}

}  // namespace
}  // namespace proca::synth
