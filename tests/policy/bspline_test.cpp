#include "hemline/policy/bspline.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "test_util.hpp"

namespace hemline::policy {
namespace {

TEST(UniformBSpline, AgreesWithCoxDeBoorAndInterpolatesTheEnds) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const int n : {4, 5, 6, 8, 10}) {
    std::vector<double> c(n);
    for (auto& v : c) v = u(rng);
    const UniformBSpline b(c, 0.5, 2.5);
    EXPECT_NEAR(b(0.5), c.front(), 1e-14);
    EXPECT_NEAR(b(2.5), c.back(), 1e-14);
    for (int s = 0; s <= 200; ++s) {
      const double t = 0.5 + 2.0 * s / 200;
      double ref = 0, unity = 0;
      for (int i = 0; i < n; ++i) {
        const double Ni = bspline_basis(b.knots(), i, 3, t);
        ref += Ni * c[i];
        unity += Ni;
      }
      EXPECT_NEAR(unity, 1.0, 1e-12) << "n " << n << " t " << t;
      EXPECT_NEAR(b(t), ref, 1e-12) << "n " << n << " t " << t;
    }
  }
}

TEST(UniformBSpline, DerivativeMatchesCentralDifferences) {
  const std::vector<double> c{0.3, 1.2, -0.4, 0.9, 0.1, 0.7};
  const UniformBSpline b(c, 0, 3.14159);
  for (int s = 1; s < 100; ++s) {
    const double t = 3.14159 * s / 100, h = 1e-6;
    EXPECT_NEAR(b.derivative(t), (b(t + h) - b(t - h)) / (2 * h), 1e-6) << t;
  }
}

TEST(UniformBSpline, ReproducesLinesAndStaysInTheHull) {
  // Control points at the Greville abscissae of a line reproduce the line exactly.
  const int n = 7;
  std::vector<double> c(n);
  const UniformBSpline probe(std::vector<double>(n, 0.0), 0, 1);
  for (int i = 0; i < n; ++i) {
    const auto& k = probe.knots();
    c[i] = 2 * (k[i + 1] + k[i + 2] + k[i + 3]) / 3 - 1;
  }
  const UniformBSpline b(c, 0, 1);
  for (int s = 0; s <= 50; ++s) EXPECT_NEAR(b(s / 50.0), 2 * s / 50.0 - 1, 1e-12);
  const std::vector<double> box{0.2, 1.5, 0.0, 1.0, 0.7};
  const UniformBSpline h(box, 0, 1);
  for (int s = 0; s <= 100; ++s) {
    EXPECT_GE(h(s / 100.0), 0.0);
    EXPECT_LE(h(s / 100.0), 1.5);
  }
}

TEST(UniformBSpline, BadInputIsNamed) {
  const std::vector<double> three{1, 2, 3};
  EXPECT_INVALID(UniformBSpline(three, 0, 1), "N >= 4");
  const std::vector<double> nan{1, 2, std::nan(""), 3};
  EXPECT_INVALID(UniformBSpline(nan, 0, 1), "control point 2");
  const std::vector<double> four{1, 2, 3, 4};
  EXPECT_INVALID(UniformBSpline(four, 1, 1), "t1 > t0");
  const UniformBSpline b(four, 0, 1);
  EXPECT_INVALID(b(1.5), "outside");
}

}  // namespace
}  // namespace hemline::policy
