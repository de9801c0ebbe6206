#include "hemline/sim/colliders.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "hemline/io/obj.hpp"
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

// Parity of the crossings of the ray x + t (1, 0.1, 0.05), t > 0, with the mesh (Möller–Trumbore).
bool inside_by_ray(const TriangleMesh& m, const Vec3& x) {
  const Vec3 dir = Vec3(1, 0.1, 0.05).normalized();
  int crossings = 0;
  for (const auto& f : m.triangles) {
    const Vec3 &a = m.vertices[f[0]], &b = m.vertices[f[1]], &c = m.vertices[f[2]];
    const Vec3 e1 = b - a, e2 = c - a, p = dir.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-15) continue;
    const Vec3 s = x - a;
    const double u = s.dot(p) / det;
    if (u < 0 || u > 1) continue;
    const Vec3 q = s.cross(e1);
    const double v = dir.dot(q) / det;
    if (v < 0 || u + v > 1) continue;
    if (e2.dot(q) / det > 0) ++crossings;
  }
  return crossings % 2 == 1;
}

TEST(Colliders, MeshColliderMatchesBruteForceOnTheScannedHead) {
  HEMLINE_REQUIRE_SHARED_DATA(data);
  // Arbitrary units, ≈ 0.0495 m each (SOURCE.md: a 15.5 cm wide head).
  TriangleMesh head = io::read_obj(data / "head-scan-leeperrysmith/LeePerrySmith.obj");
  for (auto& v : head.vertices) v *= 0.0495;
  const double r = 0.01;
  const auto collider = std::make_shared<const MeshCollider>(head, r);
  const MeshShape shape{collider};
  std::mt19937_64 rng(8);
  std::uniform_int_distribution<std::size_t> pick(0, head.vertices.size() - 1);
  std::normal_distribution<double> g(0, 0.006);
  int tested = 0;
  for (int k = 0; k < 300; ++k) {
    const Vec3 x = head.vertices[pick(rng)] + Vec3(g(rng), g(rng), g(rng));
    double brute = 1e300;
    for (const auto& f : head.triangles) {
      // Brute force by dense barycentric sampling would be slow; use the exact routine's
      // independent twin: the distance to each triangle by projection + edges.
      const Vec3 &a = head.vertices[f[0]], &b = head.vertices[f[1]], &c = head.vertices[f[2]];
      const Vec3 n = (b - a).cross(c - a).normalized();
      const Vec3 p = x - n.dot(x - a) * n;
      const double A = (b - a).cross(c - a).dot(n);
      const double l0 = (b - p).cross(c - p).dot(n) / A, l1 = (c - p).cross(a - p).dot(n) / A;
      double d;
      if (l0 >= 0 && l1 >= 0 && l0 + l1 <= 1) {
        d = std::abs(n.dot(x - a));
      } else {
        d = 1e300;
        const Vec3* v[3] = {&a, &b, &c};
        for (int e = 0; e < 3; ++e) {
          const Vec3 &s0 = *v[e], &s1 = *v[(e + 1) % 3];
          const double t = std::clamp((x - s0).dot(s1 - s0) / (s1 - s0).squaredNorm(), 0.0, 1.0);
          d = std::min(d, (x - (s0 + t * (s1 - s0))).norm());
        }
      }
      brute = std::min(brute, d);
    }
    const SurfacePoint s = closest_surface_point(shape, x);
    if (brute >= r) {
      EXPECT_TRUE(std::isinf(s.distance));
      continue;
    }
    ++tested;
    EXPECT_NEAR(std::abs(s.distance), brute, 1e-12);
    EXPECT_EQ(s.distance < 0, inside_by_ray(head, x)) << "point " << x.transpose();
  }
  EXPECT_GT(tested, 200);
  EXPECT_INVALID(MeshCollider(head, 0), "search_radius");
}

// A moved shape is the same shape: distances at moved points equal the original's.
TEST(Colliders, TransformedShapesKeepTheirDistances) {
  const Eigen::Isometry3d T =
      Eigen::Translation3d(0.1, -0.2, 0.3) * Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized());
  const std::vector<Shape> shapes{PlaneShape{Vec3(0, 0.6, 0.8), 0.2},
                                  SphereShape{{0.1, 0, 0}, 0.2},
                                  CapsuleShape{{0, 0, 0}, {0.1, 0.2, 0}, 0.03},
                                  CylinderShape{{0, 0, 0}, {0, 0, 0.2}, 0.05},
                                  BoxShape{Eigen::Isometry3d::Identity(), {0.1, 0.2, 0.3}},
                                  EllipsoidShape{}};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-0.4, 0.4);
  for (const Shape& s : shapes) {
    const Shape t = transformed(s, T);
    for (int k = 0; k < 50; ++k) {
      const Vec3 x(U(rng), U(rng), U(rng));
      EXPECT_NEAR(closest_surface_point(t, T * x).distance, closest_surface_point(s, x).distance,
                  1e-9);
    }
  }
  Eigen::Isometry3d scale = Eigen::Isometry3d::Identity();
  scale.linear() *= 2;
  EXPECT_INVALID(transformed(SphereShape{}, scale), "rigid");
}

}  // namespace
}  // namespace hemline::sim
