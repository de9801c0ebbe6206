#include "hemline/io/image_io.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace hemline::io {

TEST(DepthPng, RoundTripsInMillimetresAndTumUnits) {
  const auto dir = test::temp_dir("png");
  DepthImage d(4, 3, std::nanf(""));
  d(0, 0) = 0.5F;
  d(3, 2) = 4.095F;
  d(1, 1) = 1.2346F;
  for (double scale : {kDepthScaleMillimetre, kDepthScaleTum}) {
    write_depth_png(dir / "d.png", d, scale);
    const DepthImage r = read_depth_png(dir / "d.png", scale);
    ASSERT_EQ(r.width(), 4);
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (std::isnan(d.pixels()[i])) {
        EXPECT_TRUE(std::isnan(r.pixels()[i]));
      } else {
        EXPECT_NEAR(r.pixels()[i], d.pixels()[i], scale / 2 + 1e-7);
      }
    }
  }
  d(2, 2) = 70.0F;  // 70 000 mm do not fit in 16 bits
  EXPECT_INVALID(write_depth_png(dir / "d.png", d, kDepthScaleMillimetre), "does not fit");
  EXPECT_INVALID(read_depth_png(dir / "d.png", 0.0), "metres_per_unit");
  std::filesystem::remove_all(dir);
}

TEST(DepthPng, ColourPngIsNotADepthImage) {
  const auto dir = test::temp_dir("png");
  write_color_png(dir / "c.png", ColorImage(3, 2, Rgb8{1, 2, 3}));
  EXPECT_INVALID(read_depth_png(dir / "c.png", kDepthScaleMillimetre), "16-bit single-channel");
  const ColorImage c = read_color_image(dir / "c.png");
  EXPECT_EQ(c(2, 1), (Rgb8{1, 2, 3}));
  EXPECT_INVALID(read_color_image(dir / "none.png"), "cannot open (No such file or directory)");
  std::filesystem::remove_all(dir);
}

TEST(DepthPng, ColorizeDepthMarksInvalidBlack) {
  DepthImage d(2, 1, std::nanf(""));
  d(0, 0) = 1.0F;
  const ColorImage c = colorize_depth(d);
  EXPECT_EQ(c(1, 0), Rgb8{});
  EXPECT_NE(c(0, 0), Rgb8{});
}

TEST(DepthPng, TumFrameLoads) {
  HEMLINE_REQUIRE_SHARED_DATA(data);
  // Counted independently with OpenCV in Python: 248250 non-zero pixels, value 10920 at (320, 240).
  const DepthImage d = read_depth_png(data / "tum-rgbd-frame/TUM_depth.png", kDepthScaleTum);
  EXPECT_EQ(d.width(), 640);
  EXPECT_EQ(d.height(), 480);
  std::size_t valid = 0;
  for (float z : d.pixels()) valid += std::isfinite(z) ? 1 : 0;
  EXPECT_EQ(valid, 248250u);
  EXPECT_NEAR(d(320, 240), 10920 / 5000.0, 1e-6);
  const ColorImage c = read_color_image(data / "tum-rgbd-frame/TUM_color.png");
  EXPECT_EQ(c(320, 240), (Rgb8{252, 252, 250}));
}

}  // namespace hemline::io
