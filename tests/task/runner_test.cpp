// The study runner: results in index order whatever the threads, trials that throw recorded and
// the study going on, the journal resumed (torn last line cut, kept trials not run again) and
// refused when it is not this study's, shards that together make the whole run.
#include "hemline/task/runner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "hemline/core/error.hpp"
#include "test_util.hpp"

using namespace hemline;
using namespace hemline::task;
namespace fs = std::filesystem;

namespace {

Study squares(int n, std::atomic<int>* calls = nullptr) {
  Study s;
  s.name = "squares";
  s.settings = R"({"power": 2})";
  for (int k = 0; k < n; ++k) s.seeds.push_back(100 + static_cast<std::uint64_t>(k));
  s.run = [calls](int k, std::uint64_t seed) {
    if (calls) ++*calls;
    return nlohmann::json{{"k", k}, {"value", seed * seed}}.dump();
  };
  return s;
}

std::string text_of(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(Runner, ResultsInIndexOrderWhateverTheThreads) {
  for (int threads : {1, 2, 5}) {
    StudyOptions o;
    o.threads = threads;
    const StudyRun r = run_study(squares(13), o);
    ASSERT_EQ(r.trials.size(), 13u);
    for (int k = 0; k < 13; ++k) {
      EXPECT_EQ(r.trials[k].index, k);
      EXPECT_EQ(r.trials[k].seed, 100u + k);
      EXPECT_EQ(nlohmann::json::parse(r.trials[k].result)["value"].get<std::uint64_t>(),
                (100u + k) * (100u + k));
    }
  }
}

TEST(Runner, ATrialThatThrowsIsRecordedAndTheStudyGoesOn) {
  const fs::path dir = test::temp_dir("runner_throw");
  Study s = squares(6);
  s.run = [](int k, std::uint64_t) -> std::string {
    if (k == 2) throw InvalidArgument("trial 2: the camera is under the table");
    if (k == 4) throw 7;  // not even an exception class
    return nlohmann::json{{"k", k}}.dump();
  };
  StudyOptions o;
  o.dir = dir;
  std::vector<int> seen;
  o.progress = [&](const StudyProgress& p) { seen.push_back(p.last->index); };
  const StudyRun r = run_study(s, o);
  ASSERT_EQ(r.trials.size(), 6u);
  EXPECT_EQ(r.errors(), 2);
  EXPECT_EQ(r.trials[2].error, "trial 2: the camera is under the table");
  EXPECT_TRUE(r.trials[2].result.empty());
  EXPECT_EQ(r.trials[4].error, "an exception that is not a std::exception");
  EXPECT_TRUE(r.trials[5].ok());
  EXPECT_EQ(seen.size(), 6u);
  // The journal holds the error; a resume runs the failed trials again and keeps the others.
  EXPECT_NE(text_of(dir / "trials.jsonl").find("\"error\":\"trial 2: the camera"),
            std::string::npos);
  std::atomic<int> calls{0};
  o.resume = true;
  const StudyRun again = run_study(squares(6, &calls), o);
  EXPECT_EQ(calls.load(), 2);  // trials 2 and 4
  EXPECT_EQ(again.errors(), 0);
  for (int k : {0, 1, 3, 5}) EXPECT_TRUE(again.trials[k].kept);
  EXPECT_FALSE(again.trials[2].kept);
  fs::remove_all(dir);
}

TEST(Runner, ResumeKeepsTrialsCutsATornLineAndRefusesAnotherStudy) {
  const fs::path dir = test::temp_dir("runner_resume");
  StudyOptions o;
  o.dir = dir;
  std::atomic<int> calls{0};
  run_study(squares(5, &calls), o);
  EXPECT_EQ(calls.load(), 5);
  // An interrupted run: its last record torn half-way.
  const std::string journal = text_of(dir / "trials.jsonl");
  const std::size_t last = journal.rfind('\n', journal.size() - 2);
  std::ofstream(dir / "trials.jsonl", std::ios::trunc) << journal.substr(0, last + 10);
  o.resume = true;
  calls = 0;
  const StudyRun r = run_study(squares(7, &calls), o);
  EXPECT_EQ(calls.load(), 3);  // the torn one and the two new ones
  EXPECT_GT(r.repaired_bytes, 0);
  ASSERT_EQ(r.trials.size(), 7u);
  const std::string repaired = text_of(dir / "trials.jsonl");
  EXPECT_EQ(std::count(repaired.begin(), repaired.end(), '\n'), 7);
  // Fewer trials than kept: only those asked for come back.
  EXPECT_EQ(run_study(squares(3), o).trials.size(), 3u);
  // Another setting, another seed, another study, a damaged line: refused by name.
  Study other = squares(5);
  other.settings = R"({"power": 3})";
  EXPECT_INVALID(run_study(other, o), "another 'power'");
  other = squares(5);
  other.seeds[1] = 7;
  EXPECT_INVALID(run_study(other, o), "trial 1 was run with seed 101");
  other = squares(5);
  other.name = "cubes";
  EXPECT_INVALID(run_study(other, o), "of the study 'squares', not 'cubes'");
  std::ofstream(dir / "trials.jsonl", std::ios::app) << "{\"trial\": 3}\n";
  EXPECT_INVALID(run_study(squares(5), o), "trials.jsonl: line 8: no seed");
  // Without --resume the old run is replaced.
  o.resume = false;
  calls = 0;
  run_study(squares(2, &calls), o);
  EXPECT_EQ(calls.load(), 2);
  fs::remove_all(dir);
}

TEST(Runner, ShardsTogetherAreTheWholeRun) {
  const fs::path dir = test::temp_dir("runner_shards");
  std::set<int> all;
  for (int k = 0; k < 3; ++k) {
    StudyOptions o;
    o.dir = dir / std::to_string(k);
    fs::create_directories(o.dir);
    o.shard = Shard{k, 3};
    for (const auto& t : run_study(squares(10), o).trials) {
      EXPECT_EQ(t.index % 3, k);
      EXPECT_TRUE(all.insert(t.index).second);
    }
    EXPECT_EQ(read_study(o.dir, "squares", R"({"power": 2})").trials.size(), k == 0 ? 4u : 3u);
  }
  EXPECT_EQ(all.size(), 10u);
  EXPECT_EQ(Shard::parse("2/3").index, 1);
  EXPECT_INVALID(Shard::parse("0/3"), "K must lie in 1");
  EXPECT_INVALID(Shard::parse("4/3"), "K must lie in 1");
  EXPECT_INVALID(Shard::parse("two"), "expected K/N");
  fs::remove_all(dir);
}

TEST(Runner, MergedShardsAreByteForByteTheOneProcessRun) {
  const fs::path dir = test::temp_dir("runner_merge");
  StudyOptions one;
  one.dir = dir / "one";
  one.threads = 3;
  fs::create_directories(one.dir);
  Study st = squares(11);
  st.report = R"({"figure": "a"})";
  run_study(st, one);
  std::vector<fs::path> shards;
  for (int k : {2, 0, 1}) {  // any order
    StudyOptions o;
    o.dir = dir / ("s" + std::to_string(k));
    fs::create_directories(o.dir);
    o.shard = Shard{k, 3};
    o.threads = 2;
    run_study(st, o);
    shards.push_back(o.dir);
  }
  const StudyRecord rec = read_record(shards[1]);
  EXPECT_EQ(rec.name, "squares");
  EXPECT_EQ(rec.trials, 11);
  EXPECT_EQ(rec.shard.index, 0);
  EXPECT_EQ(rec.shard.count, 3);
  EXPECT_EQ(rec.seeds, study_seeds_hash(st.seeds));
  EXPECT_EQ(nlohmann::json::parse(rec.report)["figure"], "a");
  const MergedStudy m = merge_shards(shards);
  ASSERT_EQ(m.run.trials.size(), 11u);
  for (int k = 0; k < 11; ++k) EXPECT_EQ(m.run.trials[k].index, k);
  EXPECT_EQ(m.beyond, 0);
  fs::create_directories(dir / "merged");
  write_study(dir / "merged", m.record, m.run);
  EXPECT_EQ(text_of(dir / "merged" / "settings.json"), text_of(one.dir / "settings.json"));
  EXPECT_EQ(text_of(dir / "merged" / "trials.jsonl"), text_of(one.dir / "trials.jsonl"));
  // the journal of one run is in trial order whatever the threads
  std::istringstream lines(text_of(one.dir / "trials.jsonl"));
  std::string line;
  for (int k = 0; std::getline(lines, line); ++k)
    EXPECT_EQ(nlohmann::json::parse(line)["trial"].get<int>(), k);
  fs::remove_all(dir);
}

TEST(Runner, MergeRefusesWhatIsNotOneStudy) {
  const fs::path dir = test::temp_dir("runner_merge_bad");
  auto shard = [&](const std::string& name, Study st, Shard sh) {
    StudyOptions o;
    o.dir = dir / name;
    fs::create_directories(o.dir);
    o.shard = sh;
    run_study(st, o);
    return o.dir;
  };
  const fs::path a = shard("a", squares(6), {0, 2}), b = shard("b", squares(6), {1, 2});
  EXPECT_EQ(merge_shards({b, a}).run.trials.size(), 6u);
  Study cubes = squares(6);
  cubes.settings = R"({"power": 3})";
  EXPECT_INVALID(merge_shards({a, shard("c", cubes, {1, 2})}), "the setting 'power' differs");
  Study other_seeds = squares(6);
  other_seeds.seeds[3] = 7;
  EXPECT_INVALID(merge_shards({a, shard("d", other_seeds, {1, 2})}), "other seeds");
  EXPECT_INVALID(merge_shards({a, shard("e", squares(7), {1, 2})}), "6 and 7 trials");
  EXPECT_INVALID(merge_shards({a, shard("f", squares(6), {1, 3})}), "another shard count");
  EXPECT_INVALID(merge_shards({a}), "shard 2/2 of the study 'squares' is missing");
  EXPECT_INVALID(merge_shards({a, a, b}), "shard 1/2 is given twice");
  Study renamed = squares(6);
  renamed.name = "cubes";
  EXPECT_INVALID(merge_shards({a, shard("g", renamed, {1, 2})}),
                 "the studies 'squares' and 'cubes'");
  Study reported = squares(6);
  reported.report = R"({"panel": "b"})";
  EXPECT_INVALID(merge_shards({a, shard("h", reported, {1, 2})}), "the report's 'panel' differs");
  // b lacking a trial, or holding one of a's
  const std::string journal = text_of(b / "trials.jsonl");
  { std::ofstream(b / "trials.jsonl") << journal.substr(0, journal.find('\n') + 1); }
  EXPECT_INVALID(merge_shards({a, b}), "lacks 2 of its 3 trials (3, 5): finish it with --resume");
  {
    const std::string first_of_a = text_of(a / "trials.jsonl");
    std::ofstream(b / "trials.jsonl") << journal << first_of_a.substr(0, first_of_a.find('\n') + 1);
  }
  EXPECT_INVALID(merge_shards({a, b}), "holds trial 0, which belongs to shard 1/2");
  // a record written before shards were recorded
  { std::ofstream(a / "settings.json") << R"({"study": "squares", "settings": {"power": 2}})"; }
  EXPECT_INVALID(read_record(a), "no valid 'trials'");
  EXPECT_INVALID(read_record(dir / "none"), "missing");
  fs::remove_all(dir);
}

TEST(Runner, ResumeWithFewerTrialsKeepsTheRest) {
  const fs::path dir = test::temp_dir("runner_fewer");
  StudyOptions o;
  o.dir = dir;
  run_study(squares(8), o);
  o.resume = true;
  EXPECT_EQ(run_study(squares(5), o).trials.size(), 5u);
  // the journal keeps all eight; read as the five-trial study, merge counts three beyond it
  EXPECT_EQ(read_study(dir, "squares", R"({"power": 2})").trials.size(), 8u);
  const MergedStudy m = merge_shards({dir});
  EXPECT_EQ(m.run.trials.size(), 5u);
  EXPECT_EQ(m.beyond, 3);
  fs::remove_all(dir);
}

TEST(Runner, ASecondRunIntoTheSameDirectoryIsRefused) {
  const fs::path dir = test::temp_dir("runner_lock");
  StudyOptions o;
  o.dir = dir;
  o.threads = 1;
  std::string inner;
  Study outer = squares(2);
  outer.run = [&](int k, std::uint64_t) {
    if (k == 0) {
      try {
        run_study(squares(1), o);  // while the outer run holds the directory
      } catch (const std::exception& e) {
        inner = e.what();
      }
    }
    return nlohmann::json{{"k", k}}.dump();
  };
  EXPECT_EQ(run_study(outer, o).errors(), 0);
  EXPECT_NE(inner.find("another run is writing this study"), std::string::npos) << inner;
  EXPECT_EQ(run_study(squares(1), o).trials.size(), 1u);  // released when the run ended
  fs::remove_all(dir);
}

TEST(Runner, BadOptions) {
  StudyOptions o;
  o.threads = 0;
  EXPECT_INVALID(run_study(squares(2), o), "threads = 0");
  o.threads = 1;
  EXPECT_INVALID(run_study(squares(0), o), "has no trials");
  o.dir = "/nonexistent/hemline";
  EXPECT_INVALID(run_study(squares(1), o), "not a directory");
}

TEST(Runner, FormatDuration) {
  EXPECT_EQ(format_duration(42.4), "42 s");
  EXPECT_EQ(format_duration(185), "3 min 05 s");
  EXPECT_EQ(format_duration(3720), "1 h 02 min");
}
