// Table 4.3 in the workcell: `trials` held-up trials (held_trial.hpp) of one garment, trial k
// with seed `seed + k`, through the study runner (runner.hpp: threads, settings record, journal,
// resume, shards), with pictures of the first trials and of every detection failure, and the
// per-stage summary of the table (success shares, failure classes, the rim error's median).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "hemline/task/held_trial.hpp"
#include "hemline/task/runner.hpp"

namespace hemline::task {

struct HeldStudyOptions {
  int trials = 50;
  std::uint64_t seed = 1;  ///< trial k: seed + k
  /// Pictures (OUT/figures/K.png, K_initial.png) of trials 0 … figures − 1, of every trial whose
  /// detection failed after a good initial grasp, and of every initial grasp whose v₁ missed the
  /// opening. 0 = none.
  int figures = 3;
  StudyOptions run;  ///< run.dir = OUT/GARMENT
};

/// The part of a trial record that the table counts.
struct HeldOutcome {
  bool success = false;
  bool initial_ok = false, detection_ok = false, boundary_ok = false;
  std::string initial_failure, detection_failure, boundary_failure;
  bool v1_towards_opening = false;
  double rim_error_m = -1, detect_ms = 0;
};
/// @throws InvalidArgument for a record that is not a held trial's JSON (naming the key).
HeldOutcome held_outcome(const std::string& trial_json);

struct HeldSummary {
  std::string garment;
  int trials = 0;  ///< of the run (errors included)
  int errors = 0;  ///< trials that threw (not counted below)
  int initial_ok = 0, detection_ok = 0, detection_attempted = 0, boundary_ok = 0,
      boundary_attempted = 0, overall = 0, v1_towards_opening = 0;
  double rim_error_mm_median = 0;       ///< of the detected rims (NaN: none)
  double detect_ms_median = 0;          ///< NaN: none
  std::map<std::string, int> failures;  ///< "stage: class" → count
};
HeldSummary summarize_held(const std::string& garment, const StudyRun& run);

/// Runs the study of one garment. @throws InvalidArgument for bad settings or options, or a
///   journal that cannot be joined (runner.hpp).
StudyRun run_held_study(const HeldTrialSettings& settings, const HeldStudyOptions& options);

/// results.json of `hemline task held`: {garment: {trials, initial_grasp: [ok, n], detection,
/// boundary_grasp, overall, v1_towards_opening, rim_error_mm_median, detect_ms_median, failures,
/// errors}}.
std::string to_json(const std::vector<HeldSummary>& summaries);
/// table.md: one row per garment, and the thesis's row.
std::string to_markdown(const std::vector<HeldSummary>& summaries);
/// "a/b (p %)".
std::string share_text(int a, int b);

}  // namespace hemline::task
