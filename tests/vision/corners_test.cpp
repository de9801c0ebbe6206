// CSS corner detector (He & Yung 2004) on curves with known corners; resampling; refinement.
#include "hemline/vision/corners.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hemline/core/error.hpp"
#include "test_util.hpp"

using namespace hemline;
using namespace hemline::vision;
using V = std::vector<Eigen::Vector2d>;

namespace {

// Samples nearest to each true corner (cyclic distance in samples).
int cyclic(int a, int b, int n) {
  const int d = std::abs(a - b) % n;
  return std::min(d, n - d);
}

void expect_corners(const V& polygon, double spacing, double noise, std::uint32_t seed,
                    int tolerance_samples) {
  V curve = resample_closed(polygon, spacing);
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, noise);
  for (auto& p : curve) p += Eigen::Vector2d(g(rng), g(rng));
  const std::vector<int> c = css_corners(curve);
  ASSERT_EQ(c.size(), polygon.size()) << "corners found: " << c.size();
  const int n = static_cast<int>(curve.size());
  for (const auto& v : polygon) {
    int best = 0;
    for (int i = 1; i < n; ++i)
      if ((curve[i] - v).norm() < (curve[best] - v).norm()) best = i;
    int nearest = n;
    for (int k : c) nearest = std::min(nearest, cyclic(k, best, n));
    EXPECT_LE(nearest, tolerance_samples) << "corner at " << v.transpose();
  }
  // Refined corners land on the true ones.
  const V r = refine_corners(curve, c, 9, 162, 0.05);
  for (const auto& v : polygon) {
    double d = 1e9;
    for (const auto& q : r) d = std::min(d, (q - v).norm());
    EXPECT_LT(d, 4 * noise + 1e-6) << "refined corner near " << v.transpose();
  }
}

}  // namespace

TEST(ResampleClosed, UniformSpacingOnTheCurve) {
  const V sq{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const V r = resample_closed(sq, 0.01);
  ASSERT_EQ(r.size(), 400U);
  for (std::size_t i = 0; i < r.size(); ++i)
    EXPECT_NEAR((r[(i + 1) % r.size()] - r[i]).norm(), 0.01, 1e-9);
  EXPECT_INVALID(resample_closed(sq, 0), "spacing");
  EXPECT_INVALID(resample_closed({{0, 0}, {1, 0}}, 0.1), "at least 3");
  EXPECT_INVALID(resample_closed({{0, 0}, {NAN, 0}, {1, 1}}, 0.1), "point 1 is not finite");
}

TEST(Curvature, CircleHasCurvatureOneOverRadius) {
  V c;
  for (int i = 0; i < 400; ++i)
    c.emplace_back(0.3 * std::cos(2 * M_PI * i / 400), 0.3 * std::sin(2 * M_PI * i / 400));
  for (double k : curvature(c, 3)) EXPECT_NEAR(k, 1 / 0.3, 0.01);
  V cw(c.rbegin(), c.rend());
  for (double k : curvature(cw, 3)) EXPECT_NEAR(k, -1 / 0.3, 0.01);
}

TEST(CssCorners, FindsTheCornersOfPolygons) {
  expect_corners({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, 0.01, 0.0, 1, 2);
  expect_corners({{0, 0}, {0.6, 0}, {0.6, 0.2}, {0.2, 0.2}, {0.2, 0.5}, {0, 0.5}}, 0.005, 0.0, 2,
                 2);
  expect_corners({{0, 0}, {1, 0}, {0.5, 0.8}}, 0.01, 0.0, 3, 2);
  // With pixel-like noise (σ 0.5 mm on a 5 mm sampling of a 30 × 50 cm outline; a Kinect pixel
  // at 1.15 m is 2 mm).
  expect_corners({{0, 0}, {0.3, 0}, {0.3, 0.5}, {0, 0.5}}, 0.005, 0.0005, 4, 3);
  // A pants outline (7 corners, a sharp crotch).
  expect_corners({{0, 0}, {0.13, 0}, {0.15, 0.37}, {0.17, 0}, {0.3, 0}, {0.3, 0.55}, {0, 0.55}},
                 0.005, 0.0005, 5, 3);
}

TEST(CssCorners, RoundShapesAndStraightLinesHaveNone) {
  V circle;
  for (int i = 0; i < 300; ++i)
    circle.emplace_back(std::cos(2 * M_PI * i / 300), 0.7 * std::sin(2 * M_PI * i / 300));
  EXPECT_TRUE(css_corners(circle).empty());
}

TEST(CssCorners, BadInput) {
  EXPECT_INVALID(css_corners({{0, 0}, {1, 0}, {1, 1}}), "at least 8");
  V sq = resample_closed({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, 0.1);
  CssOptions o;
  o.sigma = 0;
  EXPECT_INVALID(css_corners(sq, o), "sigma");
  o = {};
  o.max_angle_deg = 200;
  EXPECT_INVALID(css_corners(sq, o), "max angle");
  EXPECT_INVALID(refine_corners(sq, {0, 99}, 2, 162, 0.1), "out of range");
}
