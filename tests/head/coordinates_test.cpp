#include "hemline/head/coordinates.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numbers>

#include "hemline/head/policy_path.hpp"
#include "test_util.hpp"

namespace hemline::head {
namespace {

constexpr double kPi = std::numbers::pi;

Ellipsoid tilted() {
  Ellipsoid e;
  e.center = Vec3(0.4, -0.1, 1.2);
  e.axes = Eigen::AngleAxisd(0.3, Vec3(0.2, 0.5, 1).normalized()).toRotationMatrix();
  e.a = 0.075;
  e.b = 0.095;
  e.c = 0.1;
  return e;
}

TEST(HandPosition, Equation65KnownPoints) {
  const Ellipsoid e = tilted();
  const double d = 0.01;
  auto near = [](const Vec3& x, const Vec3& y) { return (x - y).norm() < 1e-12; };
  EXPECT_TRUE(near(hand_position(e, 0, 0.3, d, robot::Hand::Right), e.center - (e.b + d) * e.v()));
  EXPECT_TRUE(near(hand_position(e, kPi, 0.3, d, robot::Hand::Left), e.center + (e.b + d) * e.v()));
  EXPECT_TRUE(
      near(hand_position(e, kPi / 2, 0, d, robot::Hand::Right), e.center + (e.a + d) * e.u()));
  EXPECT_TRUE(
      near(hand_position(e, kPi / 2, 0, d, robot::Hand::Left), e.center - (e.a + d) * e.u()));
  EXPECT_TRUE(
      near(hand_position(e, kPi / 2, kPi / 2, d, robot::Hand::Left), e.center + (e.c + d) * e.w()));
  // Every position lies on the ellipsoid with half axes (a + Δ, b + Δ, c + Δ).
  for (double t = 0; t <= kPi; t += 0.1)
    for (double p = 0; p <= kPi / 2; p += 0.1) {
      const Vec3 q =
          e.axes.transpose() * (hand_position(e, t, p, d, robot::Hand::Right) - e.center);
      const double r = std::pow(q.x() / (e.a + d), 2) + std::pow(q.y() / (e.b + d), 2) +
                       std::pow(q.z() / (e.c + d), 2);
      EXPECT_NEAR(r, 1.0, 1e-12);
    }
}

TEST(HandFrame, OrthonormalTangentAndAlongTheGradients) {
  const Ellipsoid e = tilted();
  const double d = 0.01, h = 1e-6;
  for (const robot::Hand hand : {robot::Hand::Left, robot::Hand::Right})
    for (double t = 0.2; t < kPi; t += 0.3)
      for (double p = 0.1; p < kPi / 2; p += 0.3) {
        const HandFrame f = hand_frame(e, t, p, d, hand);
        EXPECT_NEAR(f.o.norm(), 1, 1e-12);
        EXPECT_NEAR(f.p.norm(), 1, 1e-12);
        EXPECT_NEAR(f.o.dot(f.p), 0, 1e-12);
        EXPECT_NEAR((f.n - f.o.cross(f.p)).norm(), 0, 1e-12);
        // Tangent to the (a+Δ, b+Δ, c+Δ) ellipsoid: orthogonal to its gradient at Q.
        const Vec3 q = e.axes.transpose() * (f.position - e.center);
        const Vec3 g = e.axes * Vec3(q.x() / std::pow(e.a + d, 2), q.y() / std::pow(e.b + d, 2),
                                     q.z() / std::pow(e.c + d, 2));
        EXPECT_NEAR(f.o.dot(g.normalized()), 0, 1e-9);
        EXPECT_NEAR(f.p.dot(g.normalized()), 0, 1e-9);
        // Close to the finite-difference directions of eqs. 6.6–6.7 (equal only if a = c).
        const Vec3 dq_dt =
            (hand_position(e, t + h, p, d, hand) - hand_position(e, t - h, p, d, hand));
        const Vec3 dq_dp =
            (hand_position(e, t, p + h, d, hand) - hand_position(e, t, p - h, d, hand));
        EXPECT_GT(f.p.dot(dq_dt.normalized()), 0.98);
        EXPECT_GT(f.o.dot(-dq_dp.normalized()), 0.98);
      }
}

TEST(FrameLimit, MinimumHandDistanceAndPullAngles) {
  const Ellipsoid e = tilted();
  const auto limit = default_frame_limit(0.05, 0.6, 0.5);
  for (double t = 0; t <= kPi + 1e-9; t += kPi / 30) {
    for (double p = 0; p <= kPi / 2 + 1e-9; p += kPi / 12) {
      const double tt = std::min(t, kPi), pp = std::min(p, kPi / 2);
      const auto [l, r] = hand_frames(e, tt, pp, 0.01, limit);
      EXPECT_GE((l.position - r.position).norm(), 0.05 - 1e-12) << tt << " " << pp;
      const double elev = std::asin(r.p.dot(e.w()));
      if (tt < kPi / 2) {
        EXPECT_LE(elev, 0.6 + 1e-9);
        EXPECT_NEAR(r.o.dot(r.p), 0, 1e-12);
      } else {
        EXPECT_GE(elev, -0.5 - 1e-9);
        // The orientation vector is unchanged in the front half.
        EXPECT_NEAR((r.o - hand_frame(e, tt, pp, 0.01, robot::Hand::Right).o).norm(), 0, 1e-12);
      }
    }
  }
}

TEST(HeadPolicyPath, FollowsTheSplineFromBackToFront) {
  const Ellipsoid e = tilted();
  const std::vector<double> ctrl{1.2, 0.8, 0.6, 0.7, 0.9, 1.0};
  const auto path = head::head_policy_path(e, ctrl, 50);
  ASSERT_EQ(path.left.size(), 50u);
  EXPECT_NEAR(path.phi.front(), 1.2, 1e-12);
  EXPECT_NEAR(path.phi.back(), 1.0, 1e-12);
  EXPECT_LT((path.left.front().position - e.center).dot(e.v()), 0);  // starts at the back
  EXPECT_GT((path.right.back().position - e.center).dot(e.v()), 0);  // ends at the front
  const std::vector<double> bad{1.2, 0.8, 1.7, 1.0};
  EXPECT_INVALID(head::head_policy_path(e, bad), "control point 2");
}

TEST(HeadCoordinates, BadInputIsNamed) {
  Ellipsoid e = tilted();
  EXPECT_INVALID(hand_position(e, -0.1, 0, 0.01, robot::Hand::Left), "theta");
  EXPECT_INVALID(hand_position(e, 1, 2, 0.01, robot::Hand::Left), "phi");
  EXPECT_INVALID(hand_position(e, 1, 1, -0.01, robot::Hand::Left), "delta");
  e.a = 0;
  EXPECT_INVALID(validate(e), "a = 0");
  e = tilted();
  e.axes(0, 0) = 2;
  EXPECT_INVALID(validate(e), "orthonormal");
  EXPECT_INVALID(default_frame_limit(-1), "min_hand_distance");
}

}  // namespace
}  // namespace hemline::head
