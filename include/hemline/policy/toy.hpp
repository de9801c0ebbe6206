// The objective of the knit-cap task (thesis 6.3.1, eqs. 6.8–6.9) and the toy problem of 6.3.2
// (Figure 6.7) used for hyperparameter search.
//
// A policy is a B-spline path φ = B(θ), θ from the back pole (0) to the front pole (π), φ in
// [0, π/2] the azimuth (lower φ = hands further down the sides = more cap–head contact).
//
// Toy problem, defined here precisely (the thesis gives its topology, not its numbers):
//   centre curve  φ_c(θ): from φ_back at θ = 0 down to φ_min at θ_min, and up to φ_front at θ = π,
//                 each half a raised cosine: φ_c = φ_min + (φ_end − φ_min) (1 + cos(π s)) / 2 with
//                 s = θ/θ_min (back half) or (π − θ)/(π − θ_min) (front half);
//   success tube  |φ − φ_c(θ)| ≤ half_width at every sampled θ of the path (green in Fig. 6.7);
//   early failure φ < φ_c(θ) − half_width − gap at some θ (red, directly below the tube when
//                 gap = 0): the cap slipped out; θ_fail = the first such sampled θ;
//   otherwise     failure at release, θ_fail = π.
// The path is sampled at `samples` evenly spaced θ (both poles included). Delayed feedback (the
// thesis: "a stochastic delay to θ_fail using Gaussian noise"), on early failures: the observed
// θ_fail is θ_fail + ε clamped to [0, π], ε ~ N(0, σ_delay²) (DelayMode::Signed, the thesis's
// reading); DelayMode::Postpone, hemline's earlier reading, adds |ε| (a delay only postpones).
#pragma once

#include <cstdint>
#include <random>
#include <span>
#include <vector>

namespace hemline::policy {

/// How an episode ended.
enum class Outcome { Success, EarlyFailure, FailureAtRelease };

/// Eq. 6.9: f_shaped = c_contact φ_mean − (1 − c_contact) θ_fail.
double shaped_objective(double phi_mean, double theta_fail, double c_contact);
/// Eq. 6.8: −r_success on success (10 successful, 20 perfect in the real task), else f_shaped.
/// @throws InvalidArgument if c_contact is outside [0, 1] or a value is not finite.
double task_objective(Outcome outcome, double phi_mean, double theta_fail, double c_contact,
                      double r_success = 10);

struct ToyGeometry {
  double phi_back = 1.2;    ///< centre at the back pole (rad)
  double phi_min = 0.6;     ///< lowest centre (rad)
  double theta_min = 1.7;   ///< θ of the lowest centre (rad), in (0, π)
  double phi_front = 1.0;   ///< centre at the front pole (rad)
  double half_width = 0.2;  ///< tube half width (rad)
  double gap = 0.0;         ///< between the tube and the early-failure region (rad)
  int samples = 181;        ///< path samples in θ
};

/// @throws InvalidArgument if a value is not finite, θ_min outside (0, π), half_width ≤ 0,
///   gap < 0, samples < 2, or the tube leaves [0, π/2].
void validate(const ToyGeometry& g);
/// φ_c(θ).
double toy_center(const ToyGeometry& g, double theta);

struct Episode {
  Outcome outcome = Outcome::FailureAtRelease;
  double theta_fail = 0;  ///< as observed (with delay); π on success
  double phi_mean = 0;    ///< mean φ of the planned path over its samples
  double value = 0;       ///< eq. 6.8
};

/// How the Gaussian delay changes an early failure's θ_fail (see above).
enum class DelayMode { Signed, Postpone };
/// "signed", "postpone".
const char* to_string(DelayMode m);

struct ToyProblem {
  ToyGeometry geometry;
  double c_contact = 0.1;
  double r_success = 10;
  double sigma_delay = 0;  ///< rad
  DelayMode delay_mode = DelayMode::Signed;
};

/// @throws InvalidArgument on invalid geometry, c_contact outside [0, 1], σ_delay < 0.
void validate(const ToyProblem& p);

/// One episode of the policy with the given control points (N ≥ 4, each in [0, π/2]).
/// `rng` draws the delay (unused when σ_delay = 0).
/// @throws InvalidArgument if there are fewer than 4 control points or one is non-finite.
Episode toy_episode(const ToyProblem& p, std::span<const double> control, std::mt19937_64& rng);
/// Deterministic check: does the path lie in the success tube?
bool toy_success(const ToyGeometry& g, std::span<const double> control);

}  // namespace hemline::policy
