// Turning-function distance (eq. 4.8): invariances, the exact minimum against a brute-force
// dense evaluation, bad input.
#include "hemline/detect/turning.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hemline/core/error.hpp"
#include "test_util.hpp"

using namespace hemline;
using namespace hemline::detect;

namespace {

// A random simple (star-shaped) polygon, counterclockwise.
Polygon2 random_polygon(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> r(0.5, 1.5), jitter(-0.3, 0.3);
  Polygon2 p;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * (i + 0.5 + jitter(rng)) / n;
    const double rad = r(rng);
    p.emplace_back(rad * std::cos(a), rad * std::sin(a));
  }
  return p;
}

Polygon2 transformed(const Polygon2& p, double angle, double scale, const Eigen::Vector2d& t,
                     int start) {
  Polygon2 out;
  const Eigen::Rotation2Dd R(angle);
  for (std::size_t i = 0; i < p.size(); ++i)
    out.push_back(scale * (R * p[(i + start) % p.size()]) + t);
  return out;
}

// Brute force, independent of turning_distance_at: a dense grid of shifts, and for each the
// integrals of eq. 4.8 by the midpoint rule, φ minimised in closed form.
double brute_force(const TurningFunction& x, const TurningFunction& y, int shifts, int samples) {
  double best = 1e300;
  for (int k = 0; k < shifts; ++k) {
    const double u = static_cast<double>(k) / shifts;
    double s1 = 0, s2 = 0;
    for (int i = 0; i < samples; ++i) {
      const double s = (i + 0.5) / samples;
      const double f = x(s + u) - y(s);
      s1 += f / samples;
      s2 += f * f / samples;
    }
    best = std::min(best, std::sqrt(std::max(0.0, s2 - s1 * s1)));
  }
  return best;
}

}  // namespace

TEST(TurningFunction, SquareStepsAndPeriodicity) {
  const Polygon2 sq{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const TurningFunction f = turning_function(sq);
  ASSERT_EQ(f.size(), 4U);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(f.start[i], 0.25 * i, 1e-12);
    EXPECT_NEAR(f.angle[i], M_PI / 2 * i, 1e-12);
  }
  EXPECT_NEAR(f(0.3), M_PI / 2, 1e-12);
  EXPECT_NEAR(f(1.3), M_PI / 2 + 2 * M_PI, 1e-12);
  EXPECT_NEAR(f(-0.7), M_PI / 2 - 2 * M_PI, 1e-12);
  // Clockwise input is traversed counterclockwise.
  const TurningFunction g = turning_function({{0, 0}, {0, 1}, {1, 1}, {1, 0}});
  EXPECT_NEAR(g.angle[3] - g.angle[0], 1.5 * M_PI, 1e-12);
}

TEST(TurningMatch, InvariantToRotationScaleTranslationAndStartVertex) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Polygon2 p = random_polygon(rng, 5 + trial % 7);
    const double angle = 0.37 * trial - 2;
    const Polygon2 q = transformed(p, angle, 0.2 + 0.3 * trial, {3.0 - trial, 0.5 * trial},
                                   trial % static_cast<int>(p.size()));
    const TurningMatch m = match_turning(turning_function(q), turning_function(p));
    EXPECT_NEAR(m.distance, 0.0, 1e-6) << "trial " << trial;
    // q rotated by φ is p: φ = −angle (mod 2π).
    EXPECT_NEAR(std::remainder(m.rotation + angle, 2 * M_PI), 0.0, 1e-6) << "trial " << trial;
  }
}

TEST(TurningMatch, ExactMinimumEqualsBruteForce) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 12; ++trial) {
    const TurningFunction x = turning_function(random_polygon(rng, 4 + trial % 6));
    const TurningFunction y = turning_function(random_polygon(rng, 5 + trial % 4));
    const TurningMatch exact = match_turning(x, y);
    // Never above any shift's value (it is the minimum over all u) ...
    for (int k = 0; k < 200; ++k)
      EXPECT_LE(exact.distance, turning_distance_at(x, y, k / 200.0).distance + 1e-12);
    // ... equal to the dense brute force up to its grid and quadrature error ...
    const double brute = brute_force(x, y, 4000, 4000);
    EXPECT_NEAR(exact.distance, brute, 2e-3) << "trial " << trial;
    EXPECT_LE(exact.distance, brute + 1e-3);  // the midpoint rule's own error
    // ... and its reported (u, φ) reproduce it.
    EXPECT_NEAR(turning_distance_at(x, y, exact.shift).distance, exact.distance, 1e-12);
    EXPECT_NEAR(turning_distance_at(x, y, exact.shift).rotation, exact.rotation, 1e-12);
  }
}

TEST(TurningMatch, DistanceIsSymmetric) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    const TurningFunction x = turning_function(random_polygon(rng, 6));
    const TurningFunction y = turning_function(random_polygon(rng, 8));
    EXPECT_NEAR(match_turning(x, y).distance, match_turning(y, x).distance, 1e-9);
  }
}

TEST(TurningMatch, SeparatesShapes) {
  const Polygon2 sq{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const Polygon2 rect{{0, 0}, {3, 0}, {3, 1}, {0, 1}};
  const Polygon2 tri{{0, 0}, {1, 0}, {0.5, 0.9}};
  const auto d = [](const Polygon2& a, const Polygon2& b) {
    return match_turning(turning_function(a), turning_function(b)).distance;
  };
  EXPECT_GT(d(sq, rect), 0.1);
  EXPECT_GT(d(sq, tri), d(sq, rect));
}

TEST(TurningFunction, BadInput) {
  EXPECT_INVALID(turning_function({{0, 0}, {1, 0}}), "at least 3");
  EXPECT_INVALID(turning_function({{0, 0}, {1, 0}, {1, 0}, {0, 0}}), "at least 3");
  EXPECT_INVALID(turning_function({{0, 0}, {1, 0}, {2, 0}}), "zero area");
  EXPECT_INVALID(turning_function({{0, 0}, {NAN, 0}, {1, 1}}), "vertex 1 is not finite");
  // A bow tie turns by 0, not one full turn.
  EXPECT_INVALID(turning_function({{0, 0}, {1, 1}, {1, 0}, {0, 1}, {-0.5, 0.5}}), "intersects");
  EXPECT_INVALID(match_turning_grid(turning_function({{0, 0}, {1, 0}, {0, 1}}),
                                    turning_function({{0, 0}, {1, 0}, {0, 1}}), 0),
                 "shifts");
}
