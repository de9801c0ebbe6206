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

#include "hemline/policy/surrogate.hpp"
#include "hemline/policy/toy.hpp"

namespace hemline::policy {

/// The surrogate scheme of the thesis, which the study reproduces (Figure 6.8): a Euclidean k-NN
/// (k = 2) ranks λ_pre = 60 candidates and all λ evaluated ones are its choice, every generation.
/// Panel (d) adds hemline's corrected scheme (SurrogateOptions defaults) for comparison.
SurrogateOptions thesis_surrogate();

struct LearnerSettings {
  int control_points = 6;                     ///< N (= n)
  double c_contact = 0.1;                     ///< eq. 6.9
  double sigma0 = std::numbers::pi / 8;       ///< initial step size (rad)
  double sigma_delay = std::numbers::pi / 8;  ///< Gaussian delay on θ_fail (rad)
  SurrogateOptions surrogate = thesis_surrogate();
  double phi_init = 1.4;  ///< initial control points (rad)
  int episode_limit = 300;
};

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
/// 20", "pre-select 60", "pre 60, corrected" = hemline's default scheme of SurrogateOptions, "pre
/// 60 + 1/3 repl.", "1/3 replaced"), (e) k, (f) σ_delay; every other parameter at the base setting
/// (LearnerSettings defaults).
std::vector<StudyVariant> figure_6_8_variants();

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

/// A qualitative finding of the thesis (6.3.2), checked on study results.
struct Finding {
  std::string panel, claim, measured;
  bool holds = false;
};
/// Checks the seven findings on the results of figure_6_8_variants().
/// @throws InvalidArgument if a variant the findings need is missing.
std::vector<Finding> check_findings(const std::vector<VariantResult>& results);

}  // namespace hemline::policy
