#include "hemline/robot/primitive.hpp"

#include <gtest/gtest.h>

#include <random>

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

TEST(Primitive, RayHitsAgreeWithMarchingTheInsideTest) {
  // Brute force: march each ray in 0.2 mm steps and find where contains() first changes; the
  // exact hit must lie within a step of it, with an outward normal (a step along it leaves the
  // solid, a step against it enters).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  int hits = 0, misses = 0;
  for (auto type : {PrimitiveType::kBox, PrimitiveType::kEllipsoid, PrimitiveType::kCylinder,
                    PrimitiveType::kCapsule, PrimitiveType::kHalfSpace}) {
    for (int k = 0; k < 60; ++k) {
      const Eigen::Vector3d axis = Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized();
      Primitive p{type,
                  pose({0.1 * U(rng), 0.1 * U(rng), 0.1 * U(rng)}, 3 * U(rng), axis),
                  {0.2 + 0.1 * U(rng), 0.25 + 0.1 * U(rng), 0.5 + 0.1 * U(rng)},
                  "p"};
      if (type == PrimitiveType::kCapsule) p.extents.y() = p.extents.x();
      const Eigen::Vector3d o(1.5 * U(rng), 1.5 * U(rng), 1.5 * U(rng));
      const Eigen::Vector3d target(0.2 * U(rng), 0.2 * U(rng), 0.2 * U(rng));
      const Eigen::Vector3d d = (target - o).normalized();
      const double step = 2e-4;
      const bool start = p.contains(o);
      double t_march = -1;
      for (double t = step; t < 4; t += step)
        if (p.contains(o + t * d) != start) {
          t_march = t;
          break;
        }
      const auto hit = ray_hit(p, o, d);
      if (t_march < 0) {
        EXPECT_TRUE(!hit || hit->t >= 4 - step) << to_string(type) << " " << k;  // beyond the march
        ++misses;
        continue;
      }
      ASSERT_TRUE(hit.has_value()) << to_string(type) << " " << k;
      EXPECT_NEAR(hit->t, t_march, 1.5 * step) << to_string(type) << " " << k;
      const Eigen::Vector3d q = o + hit->t * d;
      EXPECT_NEAR(hit->normal.norm(), 1.0, 1e-9);
      EXPECT_FALSE(p.contains(q + 1e-5 * hit->normal)) << to_string(type) << " " << k;
      EXPECT_TRUE(p.contains(q - 1e-5 * hit->normal)) << to_string(type) << " " << k;
      ++hits;
    }
  }
  EXPECT_GT(hits, 150);
  EXPECT_GT(misses, 10);
  // A ray from inside leaves through the surface; a zero direction hits nothing.
  const Primitive ball = make_sphere("b", {0, 0, 0}, 0.5);
  EXPECT_NEAR(ray_hit(ball, {0, 0, 0}, {0, 0, 2})->t, 0.25, 1e-12);
  EXPECT_FALSE(ray_hit(ball, {0, 0, 0}, {0, 0, 0}).has_value());
}

}  // namespace hemline::robot
