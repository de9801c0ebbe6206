#include "hemline/io/rgbd.hpp"

#include <gtest/gtest.h>

#include "hemline/io/image_io.hpp"
#include "hemline/sim/synthetic.hpp"
#include "test_util.hpp"

namespace hemline::io {

TEST(Rgbd, DepthPngAndColourBecomeAWorldFrameCloud) {
  const auto dir = test::temp_dir("rgbd");
  const sim::SyntheticScene s = sim::SyntheticScene::tabletop(2);
  const Camera cam = sim::SyntheticScene::default_camera();
  DepthImage d;
  ColorImage c;
  s.render(cam, d, c);
  write_depth_png(dir / "d.png", d, kDepthScaleMillimetre);
  write_color_png(dir / "c.png", c);
  const Frame f = read_rgbd_frame(dir / "d.png", cam, kDepthScaleMillimetre, dir / "c.png", 1.5);
  EXPECT_EQ(f.cloud.count_valid(),
            static_cast<std::size_t>(std::count_if(d.pixels().begin(), d.pixels().end(),
                                                   [](float z) { return std::isfinite(z); })));
  EXPECT_EQ(f.cloud.rgb(), c.pixels());
  // The table is z = 0 in the world: table pixels come back within the mm quantisation.
  const auto& p = f.cloud.xyz(320, 400);
  EXPECT_NEAR(p.z(), 0.0, 2e-3);
  EXPECT_INVALID(
      read_rgbd_frame(dir / "d.png", Camera(Intrinsics{320, 240, 262, 262, 160, 120}, Pose()),
                      kDepthScaleMillimetre),
      "but the camera is 320 x 240");
  write_color_png(dir / "small.png", ColorImage(10, 10));
  EXPECT_INVALID(read_rgbd_frame(dir / "d.png", cam, kDepthScaleMillimetre, dir / "small.png"),
                 "registered");
  std::filesystem::remove_all(dir);
}

TEST(Rgbd, TumFrameBecomesAFrame) {
  HEMLINE_REQUIRE_SHARED_DATA(data);
  const Camera cam(Intrinsics{640, 480, 525, 525, 319.5, 239.5}, Pose("world", "camera"));
  const Frame f = read_rgbd_frame(data / "tum-rgbd-frame/TUM_depth.png", cam, kDepthScaleTum,
                                  data / "tum-rgbd-frame/TUM_color.png");
  EXPECT_EQ(f.cloud.count_valid(), 248250u);
  EXPECT_TRUE(f.cloud.has_rgb());
}

}  // namespace hemline::io
