#include "hemline/robot/primitive.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace hemline::robot {

namespace {
Eigen::Isometry3d pose(const Eigen::Vector3d& t, double angle = 0,
                       const Eigen::Vector3d& axis = Eigen::Vector3d::UnitZ()) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  X.translation() = t;
  return X;
}
}  // namespace

TEST(Primitive, BoxWithPoseAndPadding) {
  const Primitive b = make_box("b", pose({1, 0, 0}, M_PI / 2),
                               {2.0, 0.5, 1.0});  // rotated: long axis along world y
  EXPECT_TRUE(b.contains({1, 0.9, 0}));
  EXPECT_FALSE(b.contains({1.9, 0, 0}));
  EXPECT_TRUE(b.contains({1, 1.0, 0.5}));  // on the surface counts as inside
  EXPECT_FALSE(b.contains({1, 1.05, 0}));
  EXPECT_TRUE(b.contains({1, 1.05, 0}, 0.1));  // padding grows it
  EXPECT_FALSE(b.contains({std::nan(""), 0, 0}));
}

TEST(Primitive, EllipsoidCylinderCapsuleHalfSpace) {
  const Primitive e = make_ellipsoid("e", pose({0, 0, 0}), {2, 1, 1});
  EXPECT_TRUE(e.contains({0.99, 0, 0}));
  EXPECT_FALSE(e.contains({0, 0.51, 0}));
  const Primitive s = make_sphere("s", {0, 0, 1}, 0.5);
  EXPECT_TRUE(s.contains({0.28, 0.28, 1.28}));  // distance 0.485
  EXPECT_FALSE(s.contains({0.3, 0.3, 1.4}));
  const Primitive c = make_cylinder("c", pose({0, 0, 0}, M_PI / 2, Eigen::Vector3d::UnitX()), 0.1,
                                    1.0);  // axis along world −y
  EXPECT_TRUE(c.contains({0.05, 0.49, 0.05}));
  EXPECT_FALSE(c.contains({0.08, 0, 0.08}));  // radius 0.113 > 0.1
  EXPECT_FALSE(c.contains({0, 0.51, 0}));
  const Primitive k = make_capsule("k", pose({0, 0, 0}), 0.1, 1.0);  // segment z ∈ [−0.5, 0.5]
  EXPECT_TRUE(k.contains({0, 0, 0.59}));
  EXPECT_FALSE(k.contains({0, 0, 0.61}));
  EXPECT_FALSE(k.contains({0.08, 0, 0.56}));  // outside the rounded cap
  EXPECT_DOUBLE_EQ(k.extents.z(), 1.2);
  const Primitive h = make_halfspace("table", {0, 0, 0.7}, {0, 0, 1});
  EXPECT_TRUE(h.contains({5, -3, 0.7}));
  EXPECT_FALSE(h.contains({0, 0, 0.71}));
  EXPECT_TRUE(h.contains({0, 0, 0.71}, 0.02));
}

TEST(Primitive, WorldBoundsEncloseRandomInsidePoints) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> U(-1, 1);
  for (auto t : {PrimitiveType::kBox, PrimitiveType::kEllipsoid, PrimitiveType::kCylinder,
                 PrimitiveType::kCapsule}) {
    Primitive p{t, pose({U(rng), U(rng), U(rng)}, 0.7, {U(rng), U(rng), 1}), {0.4, 0.4, 0.9}, "p"};
    const auto b = p.world_bounds(0.05);
    for (int i = 0; i < 20000; ++i) {
      const Eigen::Vector3d q = p.X_world_primitive * Eigen::Vector3d(U(rng), U(rng), U(rng));
      if (p.contains(q, 0.05)) {
        ASSERT_TRUE(b.contains(q)) << to_string(t);
      }
    }
  }
}

TEST(Primitive, RejectsBadExtentsAndRotations) {
  EXPECT_INVALID(make_box("w", pose({0, 0, 0}), {1, 0, 1}), "primitive 'w': extents");
  EXPECT_INVALID(make_box("w", pose({0, 0, 0}), {1, std::nan(""), 1}), "must be finite and > 0");
  Primitive p = make_box("w", pose({0, 0, 0}), {1, 1, 1});
  p.X_world_primitive.linear() *= 1.1;
  EXPECT_INVALID(p.validate("t"), "not a proper rotation");
  Primitive c{PrimitiveType::kCapsule, Eigen::Isometry3d::Identity(), {0.2, 0.2, 0.1}, "c"};
  EXPECT_INVALID(c.validate("t"), "shorter than its diameter");
  EXPECT_INVALID(parse_primitive_type("cone"), "allowed: box");
}

}  // namespace hemline::robot
