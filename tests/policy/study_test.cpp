#include "hemline/policy/study.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace hemline::policy {
namespace {

TEST(Session, BaseSettingsUsuallyLearnTheToyTask) {
  const ToyGeometry g;
  int solved = 0;
  for (int s = 0; s < 20; ++s) {
    const auto r = run_session(g, LearnerSettings{}, 1000 + s);
    EXPECT_LE(r.episodes, 300);
    solved += r.solved;
  }
  EXPECT_GE(solved, 14);
  // Same seed, same session.
  const auto a = run_session(g, LearnerSettings{}, 7), b = run_session(g, LearnerSettings{}, 7);
  EXPECT_EQ(a.episodes, b.episodes);
  EXPECT_EQ(a.solved, b.solved);
}

TEST(Study, BadInputIsNamed) {
  EXPECT_INVALID(summarize_variant(figure_6_8_variants()[0], {}), "no sessions");
  LearnerSettings s;
  s.control_points = 3;
  EXPECT_INVALID(run_session(ToyGeometry{}, s, 1), "N = 3");
  s = {};
  s.sigma0 = 0;
  EXPECT_INVALID(run_session(ToyGeometry{}, s, 1), "sigma0");
  EXPECT_INVALID(check_findings({}), "has no variant");
}

}  // namespace
}  // namespace hemline::policy
