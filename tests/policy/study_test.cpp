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

TEST(Study, IntervalsAndVerdicts) {
  // Wilson's interval: 50 of 100 → [0.404, 0.596]; 0 of 10 → [0, 0.278].
  const Interval w = wilson_interval(50, 100);
  EXPECT_NEAR(w.lo, 0.4038, 1e-3);
  EXPECT_NEAR(w.hi, 0.5962, 1e-3);
  EXPECT_NEAR(wilson_interval(0, 10).hi, 0.2775, 1e-3);
  const Interval d = share_difference(0.5, 1000, 0.6, 1000);
  EXPECT_NEAR(0.5 * (d.lo + d.hi), 0.1, 1e-12);
  EXPECT_NEAR(d.hi - d.lo, 2 * 1.96 * std::sqrt(0.5 * 0.5 / 1000 + 0.6 * 0.4 / 1000), 1e-12);
  // The bootstrap interval of a median brackets it; of a difference of equal samples, zero.
  std::vector<int> a;
  for (int i = 0; i < 400; ++i) a.push_back(50 + (i * 37) % 100);
  const Interval m = median_interval(a, 1);
  EXPECT_LE(m.lo, 100);
  EXPECT_GE(m.hi, 99);
  const Interval z = median_difference(a, a, 1);
  EXPECT_LE(z.lo, 0);
  EXPECT_GE(z.hi, 0);
  // Verdicts on synthetic results: identical panels make every "little influence" claim hold
  // and every "A better than B" claim undecided or differing, never holding.
  std::vector<VariantResult> results;
  for (const auto& v : figure_6_8_variants()) {
    std::vector<SessionResult> sessions(500);
    for (int i = 0; i < 500; ++i) sessions[i] = {i % 10 != 0, 40 + (i * 7) % 60, StopReason::None};
    results.push_back(summarize_variant(v, sessions));
  }
  for (const Finding& f : check_findings(results)) {
    const bool likeness = f.claim.find("influence") != std::string::npos ||
                          f.claim.find("robust") != std::string::npos;
    EXPECT_EQ(f.verdict == Verdict::Holds, likeness) << f.panel << " " << f.claim;
  }
}

}  // namespace
}  // namespace hemline::policy
