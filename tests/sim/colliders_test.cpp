#include "hemline/sim/colliders.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "test_util.hpp"

namespace hemline::sim {
namespace {

// Brute force: the nearest of dense surface samples.
double brute_distance(const std::vector<Vec3>& surface, const Vec3& x) {
  double d = 1e300;
  for (const auto& s : surface) d = std::min(d, (s - x).norm());
  return d;
}

TEST(Colliders, EllipsoidClosestPointMatchesDenseSampling) {
  EllipsoidShape e;
  e.center = Vec3(0.1, -0.2, 0.3);
  e.axes = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  e.radii = Vec3(0.08, 0.1, 0.12);
  std::vector<Vec3> surface;
  const int nu = 400, nv = 200;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j <= nv; ++j) {
      const double u = 2 * std::numbers::pi * i / nu, v = std::numbers::pi * j / nv;
      surface.push_back(e.center + e.axes * Vec3(e.radii[0] * std::cos(u) * std::sin(v),
                                                 e.radii[1] * std::sin(u) * std::sin(v),
                                                 e.radii[2] * std::cos(v)));
    }
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  for (int k = 0; k < 200; ++k) {
    const Vec3 x = e.center + Vec3(u(rng), u(rng), u(rng));
    const SurfacePoint s = closest_surface_point(e, x);
    const Vec3 q = e.axes.transpose() * (s.point - e.center);
    EXPECT_NEAR(q.cwiseQuotient(e.radii).squaredNorm(), 1.0, 1e-9);  // on the surface
    EXPECT_NEAR(std::abs(s.distance), brute_distance(surface, x), 1.5e-3);
    EXPECT_LE(std::abs(s.distance), brute_distance(surface, x) + 1e-12);  // never beaten
    const bool inside =
        (e.axes.transpose() * (x - e.center)).cwiseQuotient(e.radii).squaredNorm() < 1;
    EXPECT_EQ(s.distance < 0, inside);
    if (std::abs(s.distance) > 1e-6) {  // x − point is along the normal
      EXPECT_NEAR(std::abs(s.normal.dot((x - s.point).normalized())), 1.0, 1e-6);
    }
  }
}

TEST(Colliders, KnownAnswersForTheOtherShapes) {
  EXPECT_NEAR(closest_surface_point(PlaneShape{Vec3::UnitZ(), 0.5}, Vec3(1, 2, 0.2)).distance, -0.3,
              1e-15);
  EXPECT_NEAR(closest_surface_point(SphereShape{Vec3::Zero(), 1}, Vec3(0, 3, 0)).distance, 2,
              1e-15);
  const CapsuleShape cap{Vec3::Zero(), Vec3(0, 0, 1), 0.1};
  EXPECT_NEAR(closest_surface_point(cap, Vec3(0.5, 0, 0.5)).distance, 0.4, 1e-15);
  EXPECT_NEAR(closest_surface_point(cap, Vec3(0, 0, 1.5)).distance, 0.4, 1e-15);
  const CylinderShape cyl{Vec3::Zero(), Vec3(0, 0, 1), 0.1};
  EXPECT_NEAR(closest_surface_point(cyl, Vec3(0, 0, 1.5)).distance, 0.5, 1e-15);
  EXPECT_NEAR(closest_surface_point(cyl, Vec3(0.05, 0, 0.5)).distance, -0.05, 1e-15);
  EXPECT_NEAR(closest_surface_point(cyl, Vec3(0.2, 0, 1.1)).distance, std::sqrt(0.02), 1e-15);
  BoxShape box;
  box.pose.translation() = Vec3(1, 0, 0);
  box.half_extents = Vec3(0.1, 0.2, 0.3);
  EXPECT_NEAR(closest_surface_point(box, Vec3(1, 0, 0.25)).distance, -0.05, 1e-15);
  EXPECT_NEAR(closest_surface_point(box, Vec3(1.3, 0, 0)).distance, 0.2, 1e-15);
  EXPECT_INVALID(validate(SphereShape{Vec3::Zero(), -1}), "radius");
  EXPECT_INVALID(validate(CapsuleShape{Vec3::Zero(), Vec3::Zero(), 0.1}), "distinct");
  EXPECT_INVALID(validate(PlaneShape{Vec3(0, 0, 2), 0}), "unit");
}

}  // namespace
}  // namespace hemline::sim
