#include "hemline/core/camera.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "hemline/sim/synthetic.hpp"
#include "test_util.hpp"

namespace hemline {

namespace {
Intrinsics k500() {
  Intrinsics K;
  K.width = 640;
  K.height = 480;
  K.fx = K.fy = 500;
  K.cx = 320;
  K.cy = 240;
  return K;
}
}  // namespace

TEST(Camera, ProjectsAndUnprojectsKnownValues) {
  const Camera cam(k500(), Pose("world", "camera"));
  const Eigen::Vector2d uv = cam.project({0.1, -0.2, 2.0});
  EXPECT_DOUBLE_EQ(uv.x(), 345.0);
  EXPECT_DOUBLE_EQ(uv.y(), 190.0);
  EXPECT_NEAR((cam.unproject(345, 190, 2.0) - Eigen::Vector3d(0.1, -0.2, 2.0)).norm(), 0, 1e-12);
  EXPECT_FALSE(cam.project({0, 0, -1}).allFinite());  // behind the camera
  EXPECT_NEAR(cam.ray(320, 240).z(), 1.0, 1e-12);
}

TEST(Camera, ProjectUnprojectRoundTripsRandomPixels) {
  const Camera cam(k500(), look_at({1, 2, 3}, {0, 0, 0}));
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(0, 639), V(0, 479), Z(0.3, 5);
  for (int i = 0; i < 1000; ++i) {
    const double u = U(rng), v = V(rng), z = Z(rng);
    const Eigen::Vector3d p_world = cam.X_world_camera() * cam.unproject(u, v, z);
    const Eigen::Vector2d uv = cam.project_world(p_world);
    ASSERT_NEAR(uv.x(), u, 1e-9);
    ASSERT_NEAR(uv.y(), v, 1e-9);
  }
}

TEST(Camera, FieldOfViewOfTheKinectV1) {
  const Intrinsics K = Intrinsics::from_fov(640, 480, 57.0, 43.0);
  EXPECT_NEAR(K.hfov_deg(), 57.0, 1e-9);
  EXPECT_NEAR(K.vfov_deg(), 43.0, 1e-9);
  EXPECT_DOUBLE_EQ(K.cx, 319.5);
}

TEST(Camera, RejectsBadIntrinsics) {
  Intrinsics K = k500();
  K.fx = std::nan("");
  EXPECT_INVALID(Camera(K, Pose()), "focal lengths");
  K = k500();
  K.width = 0;
  EXPECT_INVALID(Camera(K, Pose()), "must be positive");
}

TEST(Camera, DepthToCloudUsesTheCameraPose) {
  Intrinsics K = k500();
  K.width = 3;
  K.height = 2;
  K.cx = 1;
  K.cy = 0.5;
  const Camera cam(K, Pose::from_rotation_translation("world", "camera",
                                                      Eigen::Matrix3d::Identity(), {0, 0, 1}));
  DepthImage d(3, 2, std::nanf(""));
  d(1, 0) = 2.0F;
  const OrganizedCloud c = cam.depth_to_cloud(d);
  EXPECT_EQ(c.width(), 3);
  EXPECT_EQ(c.count_valid(), 1u);
  EXPECT_NEAR((c.xyz(1, 0) - Eigen::Vector3f(0, -0.5F * 2 / 500, 3)).norm(), 0, 1e-6);
  EXPECT_INVALID(cam.depth_to_cloud(DepthImage(4, 2)), "depth image is 4 x 2");
}

TEST(KinectDepthModel, KnownValues) {
  const KinectDepthModel m;
  EXPECT_NEAR(m.raw_to_metres(0), 0.30021469709058735, 1e-12);
  EXPECT_NEAR(m.raw_to_metres(600), 0.6719127120216926, 1e-12);
  EXPECT_NEAR(m.raw_to_metres(1000), 3.8484049247297385, 1e-12);
  EXPECT_TRUE(std::isnan(m.raw_to_metres(2047)));
  EXPECT_TRUE(std::isnan(m.raw_to_metres(1100)));  // a·raw + b < 0: outside the model
  EXPECT_INVALID(m.raw_to_metres(2048), "not an 11-bit value");
  EXPECT_EQ(m.metres_to_raw(2.0), 922);  // (1/2 − b)/a = 921.80
  EXPECT_EQ(m.metres_to_raw(0.5), 433);  // 433.38
  EXPECT_EQ(m.metres_to_raw(std::nan("")), 2047);
  EXPECT_EQ(m.metres_to_raw(0.1), 2047);  // nearer than raw 0 can express
}

TEST(KinectDepthModel, RoundTripsEveryRawValueAndQuantisesAsZSquared) {
  const KinectDepthModel m;
  for (std::uint16_t r = 0; r < 1084; ++r) ASSERT_EQ(m.metres_to_raw(m.raw_to_metres(r)), r) << r;
  for (double z : {0.6, 1.0, 2.0, 3.5}) {
    const std::uint16_t r = m.metres_to_raw(z);
    const double z0 = m.raw_to_metres(r), z1 = m.raw_to_metres(r + 1);
    // The secant step equals the tangent |a| z² at the midpoint to second order.
    EXPECT_NEAR((z1 - z0) / m.quantisation_step_m(0.5 * (z0 + z1)), 1.0, 2e-3) << z;
    EXPECT_NEAR(m.quantisation_step_m(z), 0.0030711016 * z * z, 1e-15);
  }
  RawDepthImage raw(2, 1, 2047);
  raw(0, 0) = 600;
  const DepthImage d = m.to_metres(raw);
  EXPECT_NEAR(d(0, 0), 0.67191, 1e-5);
  EXPECT_TRUE(std::isnan(d(1, 0)));
  EXPECT_EQ(m.to_raw(d), raw);
}

TEST(Registration, PlaneFacingBothCamerasRegistersExactly) {
  // Depth camera at the origin, colour camera 2.5 cm to its right, both looking along +z at a
  // wall z = 1: registered depth is exactly 1 wherever the wall is seen by the depth camera.
  const Camera depth_cam(k500(), Pose("world", "depth"));
  const Camera color_cam(k500(), Pose::from_rotation_translation(
                                     "world", "color", Eigen::Matrix3d::Identity(), {0.025, 0, 0}));
  DepthImage d(640, 480, 1.0F);
  const DepthImage r = register_depth_to_color(d, depth_cam, color_cam);
  // The colour camera sees the depth camera's image shifted by fx·b/z = 12.5 px to the left.
  int valid = 0;
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      if (std::isfinite(r(u, v))) {
        ++valid;
        ASSERT_NEAR(r(u, v), 1.0F, 1e-6);
      }
    }
  EXPECT_TRUE(std::isnan(r(639, 240)));
  EXPECT_TRUE(std::isfinite(r(620, 240)));
  EXPECT_NEAR(valid, 480 * (640 - 12.5), 480 * 1.0);
}

TEST(Registration, SyntheticTwoCameraSceneMatchesTheColourCamerasOwnDepth) {
  const sim::SyntheticScene scene = sim::SyntheticScene::tabletop(3);
  const Camera depth_cam = sim::SyntheticScene::default_camera();
  // Kinect-like rig: colour camera 2.5 cm along the depth camera's x axis, finer focal length.
  Intrinsics Kc;
  Kc.fx = Kc.fy = 560;
  const Eigen::Isometry3d X_wd = depth_cam.X_world_camera().isometry();
  Eigen::Isometry3d X_wc = X_wd;
  X_wc.translation() += X_wd.linear() * Eigen::Vector3d(0.025, 0, 0);
  const Camera color_cam(Kc, Pose("world", "color", X_wc));
  DepthImage dd, dc;
  ColorImage cd, cc;
  scene.render(depth_cam, dd, cd);
  scene.render(color_cam, dc, cc);
  const DepthImage r = register_depth_to_color(dd, depth_cam, color_cam);
  std::vector<double> err;
  int both = 0, truth = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (std::isfinite(dc.pixels()[i])) ++truth;
    if (std::isfinite(r.pixels()[i]) && std::isfinite(dc.pixels()[i])) {
      ++both;
      err.push_back(std::abs(r.pixels()[i] - dc.pixels()[i]));
    }
  }
  std::sort(err.begin(), err.end());
  // Pixels the colour camera sees but the depth camera does not (occlusion) are the only misses.
  EXPECT_GT(static_cast<double>(both) / truth, 0.97);
  EXPECT_LT(err[err.size() / 2], 1e-3);         // median error < 1 mm
  EXPECT_LT(err[err.size() * 95 / 100], 5e-3);  // 95 % within 5 mm (depth edges differ)
}

}  // namespace hemline
