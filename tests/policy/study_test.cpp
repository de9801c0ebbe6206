#include "hemline/policy/study.hpp"

#include <gtest/gtest.h>

#include <fstream>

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

TEST(Study, ResumesAndRejectsAnotherStudysFile) {
  const auto dir = test::temp_dir("study");
  auto variants = figure_6_8_variants();
  variants.resize(3);
  StudyOptions o;
  o.sessions = 6;
  o.threads = 2;
  o.out = dir;
  const auto first = run_study(variants, ToyGeometry{}, o);
  // Resume with more sessions: the first 6 are read back, not recomputed.
  o.sessions = 8;
  const auto second = run_study(variants, ToyGeometry{}, o);
  for (std::size_t v = 0; v < variants.size(); ++v)
    for (int s = 0; s < 6; ++s)
      EXPECT_EQ(first[v].sessions[s].episodes, second[v].sessions[s].episodes);
  // Same answers computed in memory (threads and resuming do not change results).
  StudyOptions mem;
  mem.sessions = 8;
  mem.threads = 1;
  const auto fresh = run_study(variants, ToyGeometry{}, mem);
  for (std::size_t v = 0; v < variants.size(); ++v) {
    EXPECT_DOUBLE_EQ(fresh[v].solved_share, second[v].solved_share);
    EXPECT_EQ(fresh[v].solved_after.size(), 301u);
  }
  // A truncated last line (interrupted write) is dropped and recomputed.
  { std::ofstream(dir / "sessions.csv", std::ios::app) << "N=4;c=0.1"; }
  EXPECT_NO_THROW(run_study(variants, ToyGeometry{}, o));
  ToyGeometry other;
  other.half_width = 0.25;
  EXPECT_INVALID(run_study(variants, other, o), "another study");
}

TEST(Study, BadInputIsNamed) {
  StudyOptions o;
  o.sessions = 0;
  EXPECT_INVALID(run_study(figure_6_8_variants(), ToyGeometry{}, o), "sessions = 0");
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
