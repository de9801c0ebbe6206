#include "hemline/core/frame.hpp"

#include <gtest/gtest.h>

#include "hemline/sim/synthetic.hpp"
#include "test_util.hpp"

namespace hemline {

TEST(Frame, MakeFrameColoursTheCloud) {
  const sim::SyntheticScene s = sim::SyntheticScene::tabletop(1);
  const Camera cam = sim::SyntheticScene::default_camera();
  const Frame f = s.render_frame(cam, 2.5);
  EXPECT_EQ(f.cloud.width(), 640);
  EXPECT_TRUE(f.cloud.has_rgb());
  EXPECT_EQ(f.cloud.rgb(), f.color.pixels());
  EXPECT_DOUBLE_EQ(f.time_s, 2.5);
  EXPECT_NO_THROW(f.validate("t"));
  EXPECT_INVALID(make_frame(f.depth, cam, ColorImage(10, 10)), "colour image is 10 x 10");
}

TEST(Frame, ValidateCatchesSizeMismatches) {
  Frame f;
  f.cloud = OrganizedCloud(640, 480);
  f.color = ColorImage(320, 240);
  EXPECT_INVALID(f.validate("t"), "colour image is 320 x 240");
  f.color = {};
  f.cloud = OrganizedCloud(320, 240);
  EXPECT_INVALID(f.validate("t"), "but the camera is 640 x 480");
}

}  // namespace hemline
