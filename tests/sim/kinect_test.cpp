#include "hemline/sim/kinect.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace hemline;
using namespace hemline::sim;

namespace {

// A Kinect at the world origin looking along world +z (the optical frame is the world frame).
VirtualKinect kinect_at_origin(KinectSettings s = {}) {
  return VirtualKinect(Pose("world", "kinect"), s);
}

// A wall ⟂ the optical axis at depth z, optionally turned by `tilt` about the camera's y axis.
RenderMesh wall(double z, double tilt = 0, double half = 6.0, std::uint32_t id = 1) {
  const Eigen::Isometry3d X =
      Eigen::Translation3d(0, 0, z) * Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY());
  return render_mesh(shape_mesh(BoxShape{X, {half, half, 0.001}}), "wall", id);
}

struct Stats {
  int n = 0;
  double mean = 0, sd = 0;
};

Stats depth_stats(const DepthImage& d, int u0, int u1, int v0, int v1) {
  Stats s;
  double sum = 0, sum2 = 0;
  for (int v = v0; v < v1; ++v)
    for (int u = u0; u < u1; ++u)
      if (std::isfinite(d(u, v))) {
        ++s.n;
        sum += d(u, v);
        sum2 += double(d(u, v)) * d(u, v);
      }
  s.mean = sum / s.n;
  s.sd = std::sqrt(std::max(0.0, sum2 / s.n - s.mean * s.mean));
  return s;
}

}  // namespace

TEST(VirtualKinect, SensorNumbersOfThesis411) {
  const VirtualKinect k = kinect_at_origin();
  const Intrinsics& K = k.camera().intrinsics();
  EXPECT_EQ(K.width, 640);
  EXPECT_EQ(K.height, 480);
  EXPECT_NEAR(K.hfov_deg(), 57.0, 1e-9);
  EXPECT_NEAR(K.vfov_deg(), 43.0, 1e-9);
  EXPECT_EQ(k.settings().noise.min_range, 0.5);
  EXPECT_EQ(k.settings().noise.max_range, 4.0);
  // Range: nothing before 0.5 m or beyond 4 m, everything in between.
  for (double z : {0.45, 0.7, 2.0, 3.8, 4.3}) {
    RenderScene scene;
    scene.meshes.push_back(wall(z));
    const KinectCapture c = k.capture(scene, 1);
    const Stats s = depth_stats(c.frame.depth, 0, 640, 0, 480);
    const bool inside = z > 0.5 && z < 4.0;
    EXPECT_EQ(s.n > 0.95 * 640 * 480, inside) << "z = " << z << ": " << s.n;
    if (!inside) {
      EXPECT_EQ(s.n, 0) << z;
    }
    // Raw values: 11 bit, 2047 exactly where there is no measurement.
    for (std::size_t i = 0; i < c.raw.size(); ++i) {
      ASSERT_LE(c.raw.pixels()[i], 2047);
      ASSERT_EQ(c.raw.pixels()[i] == 2047, !std::isfinite(c.frame.depth.pixels()[i]));
    }
  }
}

// The model's σ at 1 m and 2 m on a flat wall, measured as the issue asks (within 15 %), both
// with the wall facing the camera and turned by 20° (where the quantisation grid is sampled at
// many offsets); the measured depths are also unbiased to within a fraction of the step.
TEST(VirtualKinect, WallNoiseMatchesTheModel) {
  const VirtualKinect k = kinect_at_origin();
  for (double z : {1.0, 2.0}) {
    for (double tilt : {0.0, 0.35}) {
      RenderScene scene;
      scene.meshes.push_back(wall(z, tilt));
      double sd_sum = 0;
      int frames = 0;
      for (std::uint64_t seed = 0; seed < 4; ++seed, ++frames) {
        const KinectCapture c = k.capture(scene, seed);
        // Residuals from the exact render in a central 200 × 200 patch.
        double sum = 0, sum2 = 0;
        int n = 0;
        for (int v = 140; v < 340; ++v)
          for (int u = 220; u < 420; ++u) {
            const float d = c.frame.depth(u, v), e = c.truth.depth(u, v);
            if (!std::isfinite(d)) continue;
            sum += d - e;
            sum2 += double(d - e) * (d - e);
            ++n;
          }
        ASSERT_GT(n, 39000);
        const double mean = sum / n;
        sd_sum += std::sqrt(sum2 / n - mean * mean);
        EXPECT_LT(std::abs(mean), 0.25 * k.settings().depth_model.quantisation_step_m(z))
            << "z " << z << " tilt " << tilt;
      }
      const double sd = sd_sum / frames, model = k.axial_sigma(z, tilt);
      std::printf("wall at %.1f m, turned %.0f deg: sigma measured %.2f mm, model %.2f mm (%.3f)\n",
                  z, tilt * 180 / M_PI, sd * 1e3, model * 1e3, sd / model);
      EXPECT_NEAR(sd / model, 1.0, 0.15)
          << "z " << z << " tilt " << tilt << ": measured " << sd << " model " << model;
    }
  }
  // The quantisation: every depth is on the raw grid.
  RenderScene scene;
  scene.meshes.push_back(wall(1.5, 0.2));
  const KinectCapture c = k.capture(scene, 9);
  const KinectDepthModel& dm = k.settings().depth_model;
  for (std::size_t i = 0; i < c.raw.size(); i += 97)
    if (c.raw.pixels()[i] != 2047) {
      EXPECT_FLOAT_EQ(c.frame.depth.pixels()[i], float(dm.raw_to_metres(c.raw.pixels()[i])));
    }
}

TEST(VirtualKinect, ShadowFallsOnTheSideAwayFromTheProjector) {
  // A box 1 m away in front of a wall at 1.5 m; the projector is 7.5 cm to the camera's +x.
  const VirtualKinect k = kinect_at_origin();
  RenderScene scene;
  scene.meshes.push_back(wall(1.5));
  scene.meshes.push_back(render_mesh(
      shape_mesh(BoxShape{Eigen::Isometry3d(Eigen::Translation3d(0, 0, 1.0)), {0.1, 0.1, 0.02}}),
      "box", 2));
  const KinectCapture c = k.capture(scene, 3);
  int left = 0, right = 0, rows = 0, measured = 0;
  double width_sum = 0;
  for (int v = 200; v < 280; ++v) {
    int umin = 640, umax = -1;
    for (int u = 0; u < 640; ++u)
      if (c.truth.object_id(u, v) == 2) umin = std::min(umin, u), umax = std::max(umax, u);
    if (umax < 0) continue;
    ++rows;
    int w = 0;
    for (int u = 0; u < 640; ++u) {
      if (!c.shadow(u, v)) continue;
      EXPECT_EQ(c.truth.object_id(u, v), 1U);  // shadows fall on the wall, not on the box
      // Lateral jitter may fill a shadow pixel with a lit neighbour's depth, rarely.
      measured += std::isfinite(c.frame.depth(u, v));
      (u < umin ? left : right) += 1;
      w += u < umin;
    }
    width_sum += w;
  }
  ASSERT_GT(rows, 50);
  EXPECT_GT(left, 0);
  EXPECT_EQ(right, 0);
  EXPECT_LT(measured, 0.2 * left);
  // Width: disparity difference b f (1/z_box − 1/z_wall) = 0.075 · 589.4 · (1/0.99 − 1/1.5) px.
  const double f = k.camera().intrinsics().fx;
  EXPECT_NEAR(width_sum / rows, 0.075 * f * (1 / 0.99 - 1 / 1.4995), 1.5);
  // Without the shadow flag nothing is shadowed.
  KinectSettings s;
  s.noise.shadow = false;
  const KinectCapture c2 = kinect_at_origin(s).capture(scene, 3);
  for (auto x : c2.shadow.pixels()) ASSERT_EQ(x, 0);
}

TEST(VirtualKinect, GrazingSurfacesDropOut) {
  const VirtualKinect k = kinect_at_origin();
  for (double deg : {0.0, 60.0, 75.0, 85.0}) {
    RenderScene scene;
    scene.meshes.push_back(wall(2.0, deg * M_PI / 180));
    const KinectCapture c = k.capture(scene, 5);
    const Stats seen = depth_stats(c.truth.depth, 300, 340, 220, 260);
    const Stats got = depth_stats(c.frame.depth, 300, 340, 220, 260);
    ASSERT_EQ(seen.n, 1600);
    const double share = double(got.n) / seen.n;
    if (deg <= 60) {
      EXPECT_GT(share, 0.99) << deg;
    } else if (deg == 75) {
      EXPECT_NEAR(share, 0.5, 0.1) << deg;
    } else {
      EXPECT_EQ(got.n, 0) << deg;
    }
  }
}

TEST(VirtualKinect, FrameIsAnOrdinaryFrameInTheWorld) {
  const Pose X = VirtualKinect::looking_at({0.1, 0.2, 0}, 1.1, 45, 0);
  const VirtualKinect k(X);
  // Camera placement: 1.1 m from the target, 45° down, optical axis through the target.
  const Eigen::Vector3d eye = X.translation();
  EXPECT_NEAR((eye - Eigen::Vector3d(0.1, 0.2, 0)).norm(), 1.1, 1e-12);
  EXPECT_NEAR(eye.z(), 1.1 * std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(X.rotation().col(0).z(), 0, 1e-12);  // image rows are horizontal
  RenderScene scene;
  scene.meshes.push_back(render_mesh(shape_mesh(PlaneShape{}, 8, 3.0), "table", 4));
  const KinectCapture c = k.capture(scene, 11, 2.5);
  c.frame.validate("test");
  EXPECT_EQ(c.frame.time_s, 2.5);
  const Eigen::Vector3f centre = c.frame.cloud.xyz(320, 240);
  EXPECT_NEAR(centre.z(), 0.0, 0.01);  // the table, in world coordinates
  EXPECT_NEAR(centre.x(), 0.1, 0.02);
  ASSERT_EQ(c.frame.cloud.label().size(), c.frame.cloud.size());
  EXPECT_EQ(c.frame.cloud.label()[240 * 640 + 320], 4U);
  // Deterministic per seed, different across seeds.
  EXPECT_EQ(k.capture(scene, 11).raw, c.raw);
  EXPECT_NE(k.capture(scene, 12).raw, c.raw);
  // Noise off: exact up to the quantisation.
  KinectSettings s;
  s.noise.enabled = false;
  const KinectCapture e = VirtualKinect(X, s).capture(scene, 1);
  const double q = s.depth_model.quantisation_step_m(1.1);
  EXPECT_NEAR(e.frame.depth(320, 240), e.truth.depth(320, 240), 0.51 * q);
}

TEST(VirtualKinect, TruthNormalsOnRequest) {
  const Pose X = VirtualKinect::looking_at({0, 0, 0}, 1.1, 45, 0);
  RenderScene scene;
  scene.meshes.push_back(render_mesh(shape_mesh(PlaneShape{}, 8, 3.0), "table", 4));
  const KinectCapture plain = VirtualKinect(X).capture(scene, 3);
  EXPECT_EQ(plain.truth.normal.size(), 0U);  // by default: no task reads them
  KinectSettings s;
  s.truth_normals = true;
  const KinectCapture with = VirtualKinect(X, s).capture(scene, 3);
  ASSERT_EQ(with.truth.normal.size(), with.truth.depth.size());
  // The table's normal (world +z) in the camera frame, facing the camera.
  const Eigen::Vector3d up = X.isometry().linear().transpose() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(with.truth.normal(320, 240).cast<double>().dot(up), 1.0, 1e-5);
  EXPECT_EQ(with.raw, plain.raw);  // the measurement does not depend on it
  EXPECT_EQ(with.truth.object_id, plain.truth.object_id);
}

TEST(VirtualKinect, BadSettingsAreRejected) {
  KinectSettings s;
  s.noise.min_range = 5;
  EXPECT_THROW(kinect_at_origin(s), InvalidArgument);
  s = {};
  s.noise.axial_a = -1;
  EXPECT_THROW(kinect_at_origin(s), InvalidArgument);
  s = {};
  s.noise.grazing_start_deg = 85;
  s.noise.grazing_max_deg = 80;
  EXPECT_THROW(kinect_at_origin(s), InvalidArgument);
  s = {};
  s.baseline = NAN;
  EXPECT_THROW(kinect_at_origin(s), InvalidArgument);
  EXPECT_THROW(VirtualKinect::looking_at({0, 0, 0}, -1), InvalidArgument);
  EXPECT_THROW(VirtualKinect::looking_at({0, 0, 0}, 1, 90), InvalidArgument);
}
