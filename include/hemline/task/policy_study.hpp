// The Figure 6.8 study (thesis 6.3.2) through the study runner: every session of every variant
// (policy::run_session with policy::session_seed), a variant that appears in several panels run
// once, trial t = session · V + variant (V unique variants), so that more sessions resume the
// fewer. Kept in OUT/{settings.json, trials.jsonl} (runner.hpp).
#pragma once

#include <string>
#include <vector>

#include "hemline/policy/study.hpp"
#include "hemline/task/runner.hpp"

namespace hemline::task {

struct PolicyStudyOptions {
  int sessions = 1000;  ///< per variant
  StudyOptions run;
  std::string report;  ///< Study::report (the CLI's inputs, for hemline merge)
};

/// @throws InvalidArgument for sessions < 1, no variants, invalid settings, and what run_study
///   throws.
std::vector<policy::VariantResult> run_policy_study(
    const std::vector<policy::StudyVariant>& variants, const policy::ToyGeometry& geometry,
    const PolicyStudyOptions& options);

/// The variants' results from the trials of a policy study (run_policy_study's, or merged
/// shards'): trial t is session t / V of unique variant t % V. `partial` (a shard's trials):
/// variants without a session are left out rather than an error.
/// @throws InvalidArgument if a trial failed (naming the first), a record is not a session's,
///   or (not partial) a variant has no session.
std::vector<policy::VariantResult> policy_results(const std::vector<policy::StudyVariant>& variants,
                                                  const StudyRun& run, bool partial = false);

/// One line per session: variant,session,solved,episodes,stop (variants in study order).
std::string sessions_csv(const std::vector<policy::VariantResult>& results);

}  // namespace hemline::task
