#include "hemline/policy/cmaes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "test_util.hpp"

namespace hemline::policy {
namespace {

double sphere(const Vector& x) {
  return x.squaredNorm();
}

// Ellipsoid of condition 1e6 rotated by a product of Givens rotations of angle `angle`.
std::function<double(const Vector&)> rotated_ellipsoid(int n, double angle) {
  Matrix R = Matrix::Identity(n, n);
  for (int i = 0; i + 1 < n; ++i) {
    Matrix G = Matrix::Identity(n, n);
    G(i, i) = G(i + 1, i + 1) = std::cos(angle);
    G(i, i + 1) = -std::sin(angle);
    G(i + 1, i) = std::sin(angle);
    R = G * R;
  }
  return [R, n](const Vector& x) {
    const Vector z = R * x;
    double s = 0;
    for (int i = 0; i < n; ++i) s += std::pow(1e6, i / (n - 1.0)) * z[i] * z[i];
    return s;
  };
}

TEST(Cmaes, DefaultParametersMatchTheTutorial) {
  const auto p = cmaes_parameters(10, 10, 5, true);
  EXPECT_EQ(p.lambda, 10);
  EXPECT_EQ(p.mu, 5);
  double pos = 0, neg = 0;
  for (const double w : p.weights) (w > 0 ? pos : neg) += w;
  EXPECT_NEAR(pos, 1.0, 1e-14);
  EXPECT_LT(neg, 0.0);
  // μ_eff of log weights for λ = 10: 3.1672 (Hansen's tutorial, Table 1 formulas).
  EXPECT_NEAR(p.mu_eff, 3.16722, 1e-4);
  EXPECT_NEAR(p.c_1, 2 / (11.3 * 11.3 + p.mu_eff), 1e-15);
  EXPECT_NEAR(p.c_sigma, (p.mu_eff + 2) / (10 + p.mu_eff + 5), 1e-15);
  const auto passive = cmaes_parameters(10, 10, 5, false);
  for (int i = 5; i < 10; ++i) EXPECT_EQ(passive.weights[i], 0.0);
}

TEST(Cmaes, SolvesTheSphereIn10D) {
  MinimizeOptions o;
  o.cmaes.seed = 3;
  o.cmaes.target = 1e-10;
  o.cmaes.max_evaluations = 20000;
  const auto r = minimize(sphere, Vector::Constant(10, 3.0), 2.0, o);
  EXPECT_EQ(r.reason, StopReason::TargetReached);
  EXPECT_LE(r.value, 1e-10);
  EXPECT_LT(r.evaluations, 2500);  // pycma median 1466
}

TEST(Cmaes, LearnsARotatedEllipsoid) {
  const int n = 6;
  const auto f = rotated_ellipsoid(n, 0.7);
  MinimizeOptions o;
  o.cmaes.target = 1e-8;
  o.cmaes.max_evaluations = 20000;
  const auto r = minimize(f, Vector::Constant(n, 1.0), 1.0, o);
  EXPECT_EQ(r.reason, StopReason::TargetReached);
}

TEST(Cmaes, SameSeedSameRun) {
  auto run = [](std::uint64_t seed) {
    CmaesOptions o;
    o.seed = seed;
    Cmaes es(Vector::Constant(4, 1.0), 0.5, o);
    for (int g = 0; g < 20; ++g) {
      const auto& xs = es.ask();
      std::vector<double> v;
      for (const auto& x : xs) v.push_back(sphere(x));
      es.tell(v);
    }
    return es.mean();
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

TEST(Cmaes, BoundsKeepEveryCandidateInside) {
  CmaesOptions o;
  o.bounds = Bounds{Vector::Constant(3, 1.0), Vector::Constant(3, 2.0)};
  Cmaes es(Vector::Constant(3, 1.5), 3.0, o);
  // Optimum of the sphere in [1, 2]^3 is the corner (1, 1, 1).
  for (int g = 0; g < 300 && es.stop() == StopReason::None; ++g) {
    const auto& xs = es.ask();
    std::vector<double> v;
    for (const auto& x : xs) {
      for (int i = 0; i < 3; ++i) {
        EXPECT_GE(x[i], 1.0);
        EXPECT_LE(x[i], 2.0);
      }
      v.push_back(sphere(x));
    }
    es.tell(v);
  }
  EXPECT_NEAR(es.best_value(), 3.0, 1e-6);
}

TEST(Cmaes, NonFiniteValuesDoNotPoisonTheDistribution) {
  // Half of the space returns NaN: the run still converges on the finite half.
  auto f = [](const Vector& x) {
    return x[0] < 0.5 ? std::numeric_limits<double>::quiet_NaN() : (x.array() - 1).square().sum();
  };
  MinimizeOptions o;
  o.cmaes.target = 1e-8;
  o.cmaes.max_evaluations = 10000;
  const auto r = minimize(f, Vector::Constant(3, 2.0), 0.5, o);
  EXPECT_EQ(r.reason, StopReason::TargetReached);
  Cmaes es(Vector::Zero(2), 1.0);
  const auto& xs = es.ask();
  std::vector<double> nan(xs.size(), std::numeric_limits<double>::infinity());
  const Vector m = es.mean_genotype();
  es.tell(nan);
  EXPECT_EQ(es.stop(), StopReason::NonFiniteGeneration);
  EXPECT_EQ(es.mean_genotype(), m);
  EXPECT_TRUE(es.covariance().allFinite());
}

TEST(Cmaes, ActiveBeatsPassiveOnARotatedEllipsoid) {
  const int n = 10;
  const auto f = rotated_ellipsoid(n, 1.1);
  long active = 0, passive = 0;
  for (int seed = 1; seed <= 3; ++seed) {
    MinimizeOptions o;
    o.cmaes.seed = seed;
    o.cmaes.target = 1e-8;
    o.cmaes.max_evaluations = 100000;
    active += minimize(f, Vector::Constant(n, 1.0), 1.0, o).evaluations;
    o.cmaes.active = false;
    passive += minimize(f, Vector::Constant(n, 1.0), 1.0, o).evaluations;
  }
  EXPECT_GT(static_cast<double>(passive) / active, 1.25);
}

TEST(Cmaes, IpopRestartsSolveRastrigin) {
  auto rastrigin = [](const Vector& x) {
    double s = 10.0 * x.size();
    for (const double v : x) s += v * v - 10 * std::cos(2 * std::numbers::pi * v);
    return s;
  };
  int plain = 0, ipop = 0;
  for (int seed = 1; seed <= 6; ++seed) {
    MinimizeOptions o;
    o.cmaes.seed = seed;
    o.cmaes.target = 1e-8;
    o.cmaes.max_evaluations = 200000;
    plain += minimize(rastrigin, Vector::Constant(5, 3.0), 2.0, o).value <= 1e-8;
    o.restarts = 9;
    const auto r = minimize(rastrigin, Vector::Constant(5, 3.0), 2.0, o);
    ipop += r.value <= 1e-8;
    EXPECT_LE(r.evaluations, 200000);
  }
  EXPECT_GE(ipop, plain + 3);
  EXPECT_GE(ipop, 5);
}

TEST(Cmaes, BadInputIsNamed) {
  EXPECT_INVALID(Cmaes(Vector(), 1.0), "dimension 0");
  EXPECT_INVALID(Cmaes(Vector::Zero(2), 0.0), "sigma0");
  EXPECT_INVALID(Cmaes(Vector::Zero(2), -1.0), "sigma0");
  EXPECT_INVALID(Cmaes(Vector::Constant(2, std::nan("")), 1.0), "non-finite");
  CmaesOptions o;
  o.bounds = Bounds{Vector::Constant(2, 1.0), Vector::Constant(2, 0.0)};
  EXPECT_INVALID(Cmaes(Vector::Zero(2), 1.0, o), "lower < upper");
  o.bounds = Bounds{Vector::Constant(2, -1.0), Vector::Constant(3, 1.0)};
  EXPECT_INVALID(Cmaes(Vector::Zero(2), 1.0, o), "sizes");
  o.bounds = Bounds{Vector::Constant(2, 1.0), Vector::Constant(2, 2.0)};
  EXPECT_INVALID(Cmaes(Vector::Zero(2), 1.0, o), "outside the bounds");
  Cmaes es(Vector::Zero(2), 1.0);
  std::vector<double> v(3, 0.0);
  EXPECT_INVALID(es.tell(v), "no current candidate set");
  es.ask();
  EXPECT_INVALID(es.tell(v), "values for");
  const std::vector<int> idx{0, 0};
  EXPECT_INVALID(es.keep(idx, true), "given twice");
}

}  // namespace
}  // namespace hemline::policy
