// Learning sessions on the toy problem and the hyperparameter study of thesis Figure 6.8.
//
// A session learns from the initial policy (every control point at φ_init, above the tube) with
// surrogate-assisted Active-CMA-ES (control points bounded to [0, π/2]) until the current optimal
// policy — the distribution mean — lies in the success tube; it fails when it has used
// `episode_limit` (300) real episodes or the optimiser stops on its own (converged elsewhere).
// Sessions are seeded from (variant key, session index), so results do not depend on threads and
// an interrupted study resumes exactly (task::run_policy_study runs them).
#pragma once

#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "hemline/policy/cmaes.hpp"
#include "hemline/policy/surrogate.hpp"
#include "hemline/policy/toy.hpp"

namespace hemline::policy {

/// The surrogate scheme of the thesis, which the study reproduces (Figure 6.8): a Euclidean k-NN
/// (k = 2) ranks λ_pre = 60 candidates and all λ evaluated ones are its choice, every generation.
/// Panel (d) adds hemline's corrected scheme (SurrogateOptions defaults) for comparison.
SurrogateOptions thesis_surrogate();

/// The defaults are the thesis's reading where its text is explicit (6.3.2): N = 6, c_contact =
/// 0.1, σ₀ = π/8, the plain k-NN pre-selection told as an i.i.d. sample (no step clipping), a
/// signed Gaussian delay and no delay but in panel (f) (the thesis names none). φ_init and the
/// toy geometry are not given by the thesis (docs/policy.md measures how much they matter).
struct LearnerSettings {
  int control_points = 6;                ///< N (= n)
  double c_contact = 0.1;                ///< eq. 6.9
  double sigma0 = std::numbers::pi / 8;  ///< initial step size (rad)
  double sigma_delay = 0;                ///< Gaussian delay on θ_fail (rad)
  DelayMode delay_mode = DelayMode::Signed;
  SurrogateOptions surrogate = thesis_surrogate();
  /// How pre-selected steps are told to CMA-ES: None (the thesis's plain scheme) or
  /// MahalanobisClip (hemline's corrected scheme, with SurrogateOptions{}).
  PreselectionCorrection correction = PreselectionCorrection::None;
  double phi_init = 1.4;  ///< initial control points (rad)
  int episode_limit = 300;
};

/// Which reading of 6.3.2 the Figure 6.8 study follows.
enum class StudyReading {
  Thesis,  ///< LearnerSettings{}: signed delay, no base delay, no step clipping
  /// hemline's earlier choices, kept for comparison: the delay only postpones (|ε|), a base
  /// σ_delay = π/8 in every panel, the pre-selected steps clipped to Mahalanobis length
  Hemline,
};
/// "thesis", "hemline". parse: @throws InvalidArgument for other names.
const char* to_string(StudyReading r);
StudyReading parse_study_reading(const std::string& name);
/// The base settings of a reading.
LearnerSettings learner_settings(StudyReading reading);

/// @throws InvalidArgument for N < 4, σ₀ ≤ 0, φ_init outside [0, π/2], episode_limit < 1, and the
///   checks of ToyProblem (the surrogate options are checked when a session starts).
void validate(const LearnerSettings& s);

struct SessionResult {
  bool solved = false;
  int episodes = 0;  ///< real episodes used (until solved, or in all)
  StopReason stop = StopReason::None;
};

/// One learning session.
SessionResult run_session(const ToyGeometry& geometry, const LearnerSettings& settings,
                          std::uint64_t seed);

/// One line of a Figure 6.8 panel.
struct StudyVariant {
  std::string panel;  ///< "a" … "f"
  std::string label;  ///< e.g. "N = 6"
  LearnerSettings settings;
  /// Stable text of the settings (seeds and resume files use it).
  std::string key() const;
};

/// The six panels: (a) N, (b) c_contact, (c) σ₀, (d) surrogate use ("no surrogate", "pre-select
/// 20", "pre-select 60", "pre 60, corrected" = hemline's default scheme of SurrogateOptions with
/// step clipping, "pre 60 + 1/3 repl.", "1/3 replaced"), (e) k, (f) σ_delay; every other parameter
/// at the reading's base setting.
std::vector<StudyVariant> figure_6_8_variants(StudyReading reading = StudyReading::Thesis);

struct VariantResult {
  StudyVariant variant;
  std::vector<SessionResult> sessions;
  /// solved_after[e] = share of sessions solved with ≤ e episodes, e = 0 … episode_limit.
  std::vector<double> solved_after;
  double solved_share = 0;     ///< at the episode limit
  double median_episodes = 0;  ///< of the solved sessions (NaN if none)
};

/// The seed of session `session` of a variant: from its key and the index, so that a session's
/// result depends on neither the threads, the order, nor the other variants (the study itself
/// runs through task::run_policy_study).
std::uint64_t session_seed(const StudyVariant& v, int session);
/// The variant's curve and shares from its sessions. @throws InvalidArgument for no sessions.
VariantResult summarize_variant(const StudyVariant& v, std::vector<SessionResult> sessions);
/// The toy geometry as stable text (a study's settings record holds it).
std::string to_text(const ToyGeometry& g);

/// A 95 % interval.
struct Interval {
  double lo = 0, hi = 0;
};
/// Wilson's score interval of a proportion `k` of `n` (z = 1.96). @throws for n < 1.
Interval wilson_interval(int k, int n);
/// The normal-approximation interval of the difference of two proportions p_b − p_a.
Interval share_difference(double p_a, int n_a, double p_b, int n_b);
/// A percentile bootstrap interval (2000 resamples, seeded) of the median of `values`; of the
/// difference median(b) − median(a) when `a` is given. NaN bounds for empty samples.
Interval median_interval(const std::vector<int>& values, std::uint64_t seed);
Interval median_difference(const std::vector<int>& a, const std::vector<int>& b,
                           std::uint64_t seed);

/// A qualitative finding of the thesis (6.3.2), judged on study results by 95 % intervals: it
/// holds when the interval of the claimed effect lies on the claimed side (for "little
/// influence" claims: every difference within ±5 points), differs when the interval excludes the
/// claim (the effect below 2 points, or reversed; a difference beyond ±5 points), and is
/// undecided otherwise — never judged on point estimates alone.
enum class Verdict { Holds, Differs, Undecided };
const char* to_string(Verdict v);
struct Finding {
  std::string panel, claim, measured;
  Verdict verdict = Verdict::Undecided;
  bool holds() const { return verdict == Verdict::Holds; }
};
/// Checks the seven findings on the results of figure_6_8_variants().
/// @throws InvalidArgument if a variant the findings need is missing.
std::vector<Finding> check_findings(const std::vector<VariantResult>& results);

}  // namespace hemline::policy
