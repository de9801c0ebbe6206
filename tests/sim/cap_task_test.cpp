#include "hemline/sim/cap_task.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace hemline::sim {
namespace {

// The three outcomes of thesis 6.3 for documented settings (see cap_task.hpp).
TEST(CapTask, YieldsEachOfTheThreeOutcomes) {
  CapTaskSettings ok;  // grip 5 N, μ 0.6, rim pulled 9 cm below the crown
  const CapEpisode success = run_cap_on_head(ok);
  EXPECT_EQ(success.outcome, CapOutcome::Success) << to_string(success.outcome);
  EXPECT_GT(success.rim_depth, ok.min_rim_depth);
  EXPECT_LT(success.crown_gap, ok.crown_gap);
  EXPECT_LT(success.max_grasp_force, ok.grip_force);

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
}  // namespace hemline::sim
