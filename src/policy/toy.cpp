#include "hemline/policy/toy.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "hemline/core/error.hpp"
#include "hemline/policy/bspline.hpp"

namespace hemline::policy {

namespace {
constexpr double kPi = std::numbers::pi;
}

double shaped_objective(double phi_mean, double theta_fail, double c_contact) {
  return c_contact * phi_mean - (1 - c_contact) * theta_fail;
}

double task_objective(Outcome outcome, double phi_mean, double theta_fail, double c_contact,
                      double r_success) {
  require(c_contact >= 0 && c_contact <= 1, "task_objective: c_contact = ", c_contact,
          " must be in [0, 1]");
  require(std::isfinite(phi_mean) && std::isfinite(theta_fail) && std::isfinite(r_success),
          "task_objective: phi_mean = ", phi_mean, ", theta_fail = ", theta_fail,
          ", r_success = ", r_success, " must be finite");
  if (outcome == Outcome::Success) return -r_success;
  return shaped_objective(phi_mean, theta_fail, c_contact);
}

void validate(const ToyGeometry& g) {
  for (const double v : {g.phi_back, g.phi_min, g.theta_min, g.phi_front, g.half_width, g.gap})
    require(std::isfinite(v), "ToyGeometry: non-finite parameter ", v);
  require(g.theta_min > 0 && g.theta_min < kPi, "ToyGeometry: theta_min = ", g.theta_min,
          " must be in (0, pi)");
  require(g.half_width > 0, "ToyGeometry: half_width = ", g.half_width, " must be > 0");
  require(g.gap >= 0, "ToyGeometry: gap = ", g.gap, " must be >= 0");
  require(g.samples >= 2, "ToyGeometry: samples = ", g.samples, " must be >= 2");
  const double lo = std::min({g.phi_back, g.phi_min, g.phi_front}) - g.half_width;
  const double hi = std::max({g.phi_back, g.phi_min, g.phi_front}) + g.half_width;
  require(lo >= 0 && hi <= kPi / 2, "ToyGeometry: the tube spans phi in [", lo, ", ", hi,
          "], which leaves [0, pi/2]");
}

void validate(const ToyProblem& p) {
  validate(p.geometry);
  require(p.c_contact >= 0 && p.c_contact <= 1, "ToyProblem: c_contact = ", p.c_contact,
          " must be in [0, 1]");
  require(std::isfinite(p.sigma_delay) && p.sigma_delay >= 0,
          "ToyProblem: sigma_delay = ", p.sigma_delay, " must be finite and >= 0");
  require(std::isfinite(p.r_success), "ToyProblem: r_success = ", p.r_success, " must be finite");
}

double toy_center(const ToyGeometry& g, double theta) {
  if (theta <= g.theta_min) {
    const double s = theta / g.theta_min;
    return g.phi_min + (g.phi_back - g.phi_min) * (1 + std::cos(kPi * s)) / 2;
  }
  const double s = (kPi - theta) / (kPi - g.theta_min);
  return g.phi_min + (g.phi_front - g.phi_min) * (1 + std::cos(kPi * s)) / 2;
}

namespace {

struct PathScan {
  bool in_tube = true;
  double theta_fail = kPi;  ///< first θ in the early-failure region, π if none
  bool early = false;
  double phi_mean = 0;
};

PathScan scan(const ToyGeometry& g, std::span<const double> control) {
  for (std::size_t i = 0; i < control.size(); ++i)
    require(control[i] >= 0 && control[i] <= kPi / 2, "toy problem: control point ", i, " = ",
            control[i], " outside [0, pi/2]");
  const UniformBSpline path(control, 0, kPi);
  PathScan s;
  double sum = 0;
  for (int i = 0; i < g.samples; ++i) {
    const double theta = kPi * i / (g.samples - 1);
    const double phi = path(theta);
    sum += phi;
    const double c = toy_center(g, theta);
    if (std::abs(phi - c) > g.half_width) s.in_tube = false;
    if (!s.early && phi < c - g.half_width - g.gap) {
      s.early = true;
      s.theta_fail = theta;
    }
  }
  s.phi_mean = sum / g.samples;
  return s;
}

}  // namespace

const char* to_string(DelayMode m) {
  return m == DelayMode::Signed ? "signed" : "postpone";
}

bool toy_success(const ToyGeometry& g, std::span<const double> control) {
  return scan(g, control).in_tube;
}

Episode toy_episode(const ToyProblem& p, std::span<const double> control, std::mt19937_64& rng) {
  const PathScan s = scan(p.geometry, control);
  Episode e;
  e.phi_mean = s.phi_mean;
  if (s.in_tube) {
    e.outcome = Outcome::Success;
    e.theta_fail = kPi;
  } else {
    e.outcome = s.early ? Outcome::EarlyFailure : Outcome::FailureAtRelease;
    e.theta_fail = s.theta_fail;
    if (s.early && p.sigma_delay > 0) {
      std::normal_distribution<double> delay(0, p.sigma_delay);
      const double d = delay(rng);
      e.theta_fail = p.delay_mode == DelayMode::Signed ? std::clamp(e.theta_fail + d, 0.0, kPi)
                                                       : std::min(kPi, e.theta_fail + std::abs(d));
    }
  }
  e.value = task_objective(e.outcome, e.phi_mean, e.theta_fail, p.c_contact, p.r_success);
  return e;
}

}  // namespace hemline::policy
