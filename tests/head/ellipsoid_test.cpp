#include "hemline/head/ellipsoid.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "test_util.hpp"

namespace hemline::head {
namespace {

constexpr double kPi = std::numbers::pi;

Vec3 surface(const Vec3& half, double t, double p) {
  return {half[0] * std::sin(t) * std::cos(p), half[1] * std::sin(t) * std::sin(p),
          half[2] * std::cos(t)};
}

// Brute force: the nearest of a dense (θ, φ) grid, then a shrinking local grid search.
double brute_distance(const Vec3& half, const Vec3& y) {
  double best = std::numeric_limits<double>::infinity(), bt = 0, bp = 0;
  const int nt = 400, np = 800;
  for (int i = 0; i <= nt; ++i)
    for (int j = 0; j < np; ++j) {
      const double t = kPi * i / nt, p = 2 * kPi * j / np;
      const double d = (surface(half, t, p) - y).norm();
      if (d < best) {
        best = d;
        bt = t;
        bp = p;
      }
    }
  for (double step = kPi / nt; step > 1e-12; step *= 0.5)
    for (int rep = 0; rep < 4; ++rep)
      for (int dt = -1; dt <= 1; ++dt)
        for (int dp = -1; dp <= 1; ++dp) {
          const double t = bt + dt * step, p = bp + dp * step;
          const double d = (surface(half, t, p) - y).norm();
          if (d < best) {
            best = d;
            bt = t;
            bp = p;
          }
        }
  return best;
}

void expect_optimal(const Vec3& half, const Vec3& y, const ClosestPoint& c) {
  // On the surface, and p − x along the normal (the Lagrange condition).
  EXPECT_NEAR(c.point.cwiseQuotient(half).squaredNorm(), 1.0, 1e-12) << y.transpose();
  const Vec3 n = c.point.cwiseQuotient(half.cwiseProduct(half)).normalized();
  const Vec3 r = y - c.point;
  if (r.norm() > 1e-9) {
    EXPECT_LT(r.normalized().cross(n).norm(), 1e-7) << y.transpose();
  }
  EXPECT_EQ(c.inside, y.cwiseQuotient(half).squaredNorm() < 1);
}

TEST(PointEllipsoidDistance, AgreesWithDenseSampling) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-0.25, 0.25);
  for (const Vec3& half : {Vec3(0.075, 0.1, 0.1), Vec3(0.12, 0.05, 0.08), Vec3(0.1, 0.1, 0.1),
                           Vec3(0.03, 0.09, 0.2)}) {
    for (int k = 0; k < 12; ++k) {
      const Vec3 y(U(rng), U(rng), U(rng));
      const ClosestPoint c = closest_point_local(half, y);
      const double b = brute_distance(half, y);
      EXPECT_NEAR(c.distance, b, 1e-9) << "half " << half.transpose() << " y " << y.transpose();
      expect_optimal(half, y, c);
    }
  }
}

TEST(PointEllipsoidDistance, InsidePointsAndDegenerateCoordinates) {
  const Vec3 half(0.12, 0.09, 0.06);
  // The centre: the nearest point is the end of the shortest axis.
  ClosestPoint c = closest_point_local(half, Vec3::Zero());
  EXPECT_NEAR(c.distance, 0.06, 1e-15);
  EXPECT_TRUE(c.inside);
  // On the axes and coordinate planes, inside and outside (Eberly's special cases).
  for (const Vec3& y :
       {Vec3(0.05, 0, 0), Vec3(0.3, 0, 0), Vec3(0, 0.04, 0), Vec3(0, 0, 0.2), Vec3(0.02, 0.03, 0),
        Vec3(0.2, 0.01, 0), Vec3(0.02, 0, 0.01), Vec3(0, 0.05, 0.03), Vec3(0.1, 0, 0),
        Vec3(-0.07, 0.0, -0.02), Vec3(0.0, -0.2, 0.0), Vec3(0.01, 0.01, 0.01)}) {
    c = closest_point_local(half, y);
    EXPECT_NEAR(c.distance, brute_distance(half, y), 1e-9) << y.transpose();
    expect_optimal(half, y, c);
  }
  // A point on the surface has distance 0 (to rounding).
  const Vec3 s = surface(half, 1.0, 2.0);
  EXPECT_LT(closest_point_local(half, s).distance, 1e-15);
}

TEST(PointEllipsoidDistance, WorldFrameMatchesLocalFrame) {
  Ellipsoid e;
  e.center = Vec3(0.3, -0.2, 0.9);
  e.axes = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  e.a = 0.07;
  e.b = 0.1;
  e.c = 0.1;
  const Vec3 p(0.45, -0.1, 1.0);
  const ClosestPoint w = closest_point(e, p);
  const ClosestPoint l = closest_point_local(Vec3(e.a, e.b, e.c), to_local(e, p));
  EXPECT_NEAR(w.distance, l.distance, 1e-15);
  EXPECT_LT((w.point - (e.center + e.axes * l.point)).norm(), 1e-15);
  EXPECT_NEAR(distance(e, p), brute_distance(Vec3(e.a, e.b, e.c), to_local(e, p)), 1e-9);
}

TEST(PointEllipsoidDistance, BadInputIsNamed) {
  Ellipsoid e;
  e.a = -1;
  EXPECT_INVALID(closest_point(e, Vec3::Zero()), "a = -1");
  e.a = 0.1;
  EXPECT_INVALID(distance(e, Vec3(std::nan(""), 0, 0)), "not finite");
}

}  // namespace
}  // namespace hemline::head
