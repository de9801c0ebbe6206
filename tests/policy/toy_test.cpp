#include "hemline/policy/toy.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <vector>

#include "test_util.hpp"

namespace hemline::policy {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Objective, Equations68And69) {
  EXPECT_DOUBLE_EQ(shaped_objective(1.0, 2.0, 0.1), 0.1 * 1.0 - 0.9 * 2.0);
  EXPECT_DOUBLE_EQ(task_objective(Outcome::Success, 1.0, kPi, 0.1), -10);
  EXPECT_DOUBLE_EQ(task_objective(Outcome::Success, 1.0, kPi, 0.1, 20), -20);
  EXPECT_DOUBLE_EQ(task_objective(Outcome::EarlyFailure, 0.5, 1.0, 0.3), 0.3 * 0.5 - 0.7 * 1.0);
  EXPECT_INVALID(task_objective(Outcome::Success, 1, 1, 1.5), "c_contact");
  EXPECT_INVALID(task_objective(Outcome::EarlyFailure, std::nan(""), 1, 0.1), "finite");
}

TEST(ToyProblem, TheThreeOutcomesOfFigure67) {
  ToyProblem p;
  p.sigma_delay = 0;
  std::mt19937_64 rng(1);
  const auto& g = p.geometry;
  // A path that follows the tube centre closely (many control points at the centre).
  std::vector<double> centre(40);
  for (int i = 0; i < 40; ++i) centre[i] = toy_center(g, kPi * i / 39);
  // Control points are not on the curve, but with 40 of them the spline is within 0.02 rad.
  const Episode ok = toy_episode(p, centre, rng);
  EXPECT_EQ(ok.outcome, Outcome::Success);
  EXPECT_DOUBLE_EQ(ok.value, -10);
  // High everywhere: no contact → failure at release, θ_fail = π.
  const std::vector<double> high(6, 1.45);
  const Episode rel = toy_episode(p, high, rng);
  EXPECT_EQ(rel.outcome, Outcome::FailureAtRelease);
  EXPECT_DOUBLE_EQ(rel.theta_fail, kPi);
  EXPECT_NEAR(rel.value, 0.1 * 1.45 - 0.9 * kPi, 1e-12);
  // Low everywhere: enters the red region where the centre first exceeds φ + half width.
  const std::vector<double> low(6, 0.3);
  const Episode early = toy_episode(p, low, rng);
  EXPECT_EQ(early.outcome, Outcome::EarlyFailure);
  EXPECT_DOUBLE_EQ(early.theta_fail, 0.0);  // the back pole centre (1.2) is far above 0.3
  // Lower is better until the red region is entered (the shaped term's trade-off).
  const std::vector<double> mid(6, 1.3);
  EXPECT_LT(toy_episode(p, mid, rng).value, rel.value);
}

TEST(ToyProblem, TheDelayIsASignedGaussianClampedToThePath) {
  // The thesis: "a stochastic delay to θ_fail using Gaussian noise". A path that leaves the tube
  // downwards half-way fails early at θ₀; the observed θ_fail is θ₀ + ε, ε ~ N(0, σ²), clamped to
  // [0, π] (DelayMode::Signed) — earlier as often as later.
  ToyProblem p;
  const std::vector<double> dip{1.2, 1.2, 0.9, 0.2, 0.2, 0.2};
  std::mt19937_64 rng(9);
  const Episode exact = toy_episode(p, dip, rng);
  ASSERT_EQ(exact.outcome, Outcome::EarlyFailure);
  const double t0 = exact.theta_fail;
  ASSERT_GT(t0, 0.8);
  ASSERT_LT(t0, kPi - 0.8);
  p.sigma_delay = 0.2;
  double sum = 0, sq = 0;
  int earlier = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const double d = toy_episode(p, dip, rng).theta_fail - t0;
    sum += d;
    sq += d * d;
    earlier += d < 0;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.015);           // unbiased (4σ/√n of the mean)
  EXPECT_NEAR(std::sqrt(sq / n), 0.2, 0.01);  // SD σ
  EXPECT_NEAR(static_cast<double>(earlier) / n, 0.5, 0.03);
  // Clamped at the path's start: a failure at θ = 0 is never reported before it.
  const std::vector<double> low(6, 0.3);
  p.sigma_delay = kPi / 4;
  int at_zero = 0;
  for (int i = 0; i < 2000; ++i) {
    const Episode e = toy_episode(p, low, rng);
    EXPECT_GE(e.theta_fail, 0.0);
    EXPECT_LE(e.theta_fail, kPi);
    at_zero += e.theta_fail == 0.0;
  }
  EXPECT_NEAR(at_zero / 2000.0, 0.5, 0.04);
  // hemline's earlier reading: the delay only postpones, E|ε| = σ √(2/π).
  p.delay_mode = DelayMode::Postpone;
  p.sigma_delay = 0.2;
  sum = 0;
  for (int i = 0; i < n; ++i) {
    const double d = toy_episode(p, dip, rng).theta_fail - t0;
    EXPECT_GE(d, 0.0);
    sum += d;
  }
  EXPECT_NEAR(sum / n, 0.2 * std::sqrt(2 / kPi), 0.01);
}

TEST(ToyProblem, BadInputIsNamed) {
  ToyGeometry g;
  g.theta_min = 4;
  EXPECT_INVALID(validate(g), "theta_min");
  g = {};
  g.phi_back = 1.55;
  EXPECT_INVALID(validate(g), "leaves [0, pi/2]");
  ToyProblem p;
  p.sigma_delay = -1;
  EXPECT_INVALID(validate(p), "sigma_delay");
  std::mt19937_64 rng(1);
  const std::vector<double> out{0.1, 0.2, 2.0, 0.3};
  EXPECT_INVALID(toy_episode(p, out, rng), "control point 2");
}

}  // namespace
}  // namespace hemline::policy
