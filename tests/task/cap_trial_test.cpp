#include "hemline/task/cap_trial.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>

#include "test_util.hpp"

namespace hemline::task {
namespace {

// The three outcomes of thesis 6.3 for documented settings (see cap_task.hpp).
TEST(CapTask, YieldsEachOfTheThreeOutcomes) {
  CapTaskSettings ok;  // grip 5 N, rim pulled 8.5 cm below the crown
  // Whether a cap stays on in the firmness test is a bifurcation: rounding-level changes of the
  // solver flip single episodes near the threshold (measured: the outcome at one μ changes with
  // the order of floating-point operations; pulled 9 cm down the crown lifts off by 3.4–4 cm,
  // just past the 3 cm criterion). The claim tested: with the rim pulled 8.5 cm down, at least
  // two of μ = 0.7, 0.8, 0.9 succeed (measured: all three, and μ 0.5 and 1.0), each with the
  // success criteria met.
  int successes = 0;
  for (double mu : {0.7, 0.8, 0.9}) {
    CapTaskSettings s = ok;
    s.friction = mu;
    const CapEpisode e = run_cap_on_head(s);
    EXPECT_LT(e.max_grasp_force, ok.grip_force) << mu;
    if (e.outcome != CapOutcome::Success) continue;
    ++successes;
    EXPECT_GT(e.rim_depth, ok.min_rim_depth) << mu;
    EXPECT_LT(e.crown_gap, ok.crown_gap) << mu;
  }
  EXPECT_GE(successes, 2);

  CapTaskSettings weak = ok;  // the cap slips out between thumb and forefinger
  weak.grip_force = 0.2;
  const CapEpisode early = run_cap_on_head(weak);
  EXPECT_EQ(early.outcome, CapOutcome::EarlyFailure) << to_string(early.outcome);
  EXPECT_GT(early.slip_time, 0.0);

  CapTaskSettings shallow = ok;  // too little contact: it falls off in the firmness test
  shallow.pull_depth = 0.02;
  EXPECT_EQ(run_cap_on_head(shallow).outcome, CapOutcome::FailureAtRelease);

  CapTaskSettings slippery = ok;  // no friction to hold it
  slippery.friction = 0.05;
  EXPECT_EQ(run_cap_on_head(slippery).outcome, CapOutcome::FailureAtRelease);
}

// A batch through the study runner: the same episodes as one at a time, in order, in the CSV.
TEST(CapTask, BatchEqualsSerialEpisodes) {
  StudyOptions o;
  o.threads = 2;
  const StudyRun run = run_cap_study(7, 2, o);
  ASSERT_EQ(run.trials.size(), 2u);
  EXPECT_NE(random_cap_settings(7, 0).friction, random_cap_settings(7, 1).friction);
  for (int k = 0; k < 2; ++k) {
    const CapEpisode serial = run_cap_on_head(random_cap_settings(7, k));
    const auto j = nlohmann::json::parse(run.trials[k].result);
    EXPECT_EQ(j["outcome"].get<std::string>(), to_string(serial.outcome)) << k;
    EXPECT_EQ(j["rim_depth_m"].get<double>(), serial.rim_depth) << k;  // bit-identical
    EXPECT_EQ(j["grip_n"].get<double>(), random_cap_settings(7, k).grip_force);
  }
  const CapSummary c = summarize_cap(run);
  int n = 0;
  for (const auto& [name, count] : c.outcomes) n += count;
  EXPECT_EQ(n, 2);
  const std::string csv = cap_episodes_csv(7, run);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);
  EXPECT_EQ(csv.rfind("episode,seed,grip_n", 0), 0u);
  EXPECT_INVALID(run_cap_study(7, 0, o), "episodes = 0");
}

TEST(CapTask, BadSettingsAreNamed) {
  CapTaskSettings s;
  s.grip_force = 0;
  EXPECT_INVALID(run_cap_on_head(s), "grip_force");
  s = {};
  s.friction = -1;
  EXPECT_INVALID(run_cap_on_head(s), "friction");
  s = {};
  s.head_radii.x() = 0;
  EXPECT_INVALID(run_cap_on_head(s), "radii");
}

}  // namespace
}  // namespace hemline::task
