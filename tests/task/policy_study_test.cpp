// The Figure 6.8 study through the runner: more sessions resume the fewer, results do not depend
// on threads or resuming, another study's journal is refused.
#include "hemline/task/policy_study.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "test_util.hpp"

namespace hemline::task {
namespace {

TEST(PolicyStudy, ResumesAndRejectsAnotherStudysJournal) {
  const auto dir = test::temp_dir("policy_study");
  auto variants = policy::figure_6_8_variants();
  variants.resize(3);
  PolicyStudyOptions o;
  o.sessions = 6;
  o.run.threads = 2;
  o.run.dir = dir;
  const auto first = run_policy_study(variants, policy::ToyGeometry{}, o);
  // Resume with more sessions: the first 6 are read back, not recomputed.
  o.sessions = 8;
  o.run.resume = true;
  int ran = 0;
  o.run.progress = [&](const StudyProgress& p) { ran += !p.last->kept; };
  const auto second = run_policy_study(variants, policy::ToyGeometry{}, o);
  EXPECT_EQ(ran, 2 * 3);
  for (std::size_t v = 0; v < variants.size(); ++v)
    for (int s = 0; s < 6; ++s)
      EXPECT_EQ(first[v].sessions[s].episodes, second[v].sessions[s].episodes);
  // Same answers computed in memory (threads and resuming do not change results).
  PolicyStudyOptions mem;
  mem.sessions = 8;
  mem.run.threads = 1;
  const auto fresh = run_policy_study(variants, policy::ToyGeometry{}, mem);
  for (std::size_t v = 0; v < variants.size(); ++v) {
    EXPECT_DOUBLE_EQ(fresh[v].solved_share, second[v].solved_share);
    EXPECT_EQ(fresh[v].solved_after.size(), 301u);
    for (int s = 0; s < 8; ++s) EXPECT_EQ(fresh[v].sessions[s].stop, second[v].sessions[s].stop);
  }
  const std::string csv = sessions_csv(fresh);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 3 * 8);
  // Another geometry: refused by name.
  policy::ToyGeometry other;
  other.half_width = 0.25;
  EXPECT_INVALID(run_policy_study(variants, other, o), "another 'geometry'");
  o.sessions = 0;
  EXPECT_INVALID(run_policy_study(variants, policy::ToyGeometry{}, o), "sessions = 0");
}

}  // namespace
}  // namespace hemline::task
