#include "hemline/sim/synthetic.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace hemline::sim {

TEST(SyntheticScene, CameraStraightDownSeesTheTableAtItsHeight) {
  SyntheticScene s;  // empty table
  const Camera cam(Intrinsics{}, look_at({0, 0, 0.9}, {0, 0, 0}, Eigen::Vector3d::UnitY()));
  DepthImage d;
  ColorImage c;
  s.render(cam, d, c);
  // Every pixel sees the table (at 0.9 m the view is 1.10 m x 0.82 m, the table 1.2 m x 1.2 m).
  for (float z : d.pixels()) ASSERT_NEAR(z, 0.9F, 1e-5);
}

TEST(SyntheticScene, BoxTopIsNearerThanTheTable) {
  SyntheticScene s;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0, 0, 0.15);
  s.objects.push_back({robot::make_box("box", X, {0.2, 0.2, 0.3}), Rgb8{255, 0, 0}});
  const Camera cam(Intrinsics{}, look_at({0, 0, 1.0}, {0, 0, 0}, Eigen::Vector3d::UnitY()));
  DepthImage d;
  ColorImage c;
  s.render(cam, d, c);
  EXPECT_NEAR(d(320, 240), 0.7F, 1e-5);
  EXPECT_NEAR(d(5, 5), 1.0F, 1e-5);
  EXPECT_GT(c(320, 240).r, 100);
}

}  // namespace hemline::sim
