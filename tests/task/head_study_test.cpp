#include "hemline/task/head_study.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "hemline/core/error.hpp"
#include "test_util.hpp"

namespace hemline::task {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

TEST(HeadStudy, ATrialFitsAScanAndScoresItAgainstThePlacedMesh) {
  HEMLINE_REQUIRE_SHARED_DATA(data);
  HeadStudyOptions o;
  o.shared_data = data;
  for (const auto& head : head_model_names()) {
    const json r = json::parse(run_head_trial(o, head, 10001));
    ASSERT_TRUE(r["ok"].get<bool>()) << head << ": " << r["reason"];
    EXPECT_LT(r["rmsd_visible_mm"].get<double>(), 4.0) << head;
    EXPECT_LT(r["nose_error_mm"].get<double>(), 10.0) << head;
    EXPECT_LT(std::abs(r["yaw_error_deg"].get<double>()), 4.0) << head;
    EXPECT_GT(r["a_mm"].get<double>(), 60.0) << head;
    EXPECT_LT(r["a_mm"].get<double>(), 110.0) << head;
    EXPECT_TRUE(r["rmsd_mesh_mm"].is_number()) << head;
    EXPECT_EQ(r["rmsd_per_generation_mm"].size(), 31u) << head;
    // The record depends only on the options and the seed.
    EXPECT_EQ(json::parse(run_head_trial(o, head, 10001))["a_mm"], r["a_mm"]) << head;
  }
}

TEST(HeadStudy, ASecondViewLetsTheNineParameterFitFindTheBackOfTheHead) {
  HEMLINE_REQUIRE_SHARED_DATA(data);
  HeadStudyOptions o;
  o.shared_data = data;
  const json one = json::parse(run_head_trial(o, "assistive_male", 10001));
  o.views = 2;
  o.fit.full = true;
  const json two = json::parse(run_head_trial(o, "assistive_male", 10001));
  ASSERT_TRUE(two["ok"].get<bool>()) << two["reason"];
  EXPECT_GT(two["upper_points"].get<int>(), one["upper_points"].get<int>());
  // The thesis's view alone leaves the back to the proportions (≈ 11 mm); both views bound it.
  EXPECT_LT(two["rmsd_mesh_mm"].get<double>(), 0.6 * one["rmsd_mesh_mm"].get<double>());
  EXPECT_EQ(two["nose_error_mm"], one["nose_error_mm"]);  // the landmarks: the first view's
}

TEST(HeadStudy, StudyRunsSummarisesAndRefusesAnotherStudysJournal) {
  HEMLINE_REQUIRE_SHARED_DATA(data);
  const fs::path dir = fs::temp_directory_path() / "hemline_head_study_test";
  fs::remove_all(dir);
  HeadStudyOptions o;
  o.shared_data = data;
  o.heads = {"assistive_male"};
  o.placements = 2;
  o.run.dir = dir;
  const StudyRun run = run_head_study(o);
  ASSERT_EQ(run.trials.size(), 2u);
  EXPECT_EQ(run.trials[0].seed, 10001u);
  EXPECT_EQ(run.trials[1].seed, 10002u);
  const HeadStudySummary s = summarize_head_study(run);
  EXPECT_EQ(s.heads.at("assistive_male").ok, 2);
  EXPECT_EQ(s.heads.at("all").trials, 2);
  EXPECT_EQ(s.heads.at("assistive_male").curve_mean_mm.size(), 31u);
  EXPECT_NE(to_markdown(s).find("| assistive_male | 2/2 |"), std::string::npos) << to_markdown(s);
  // Another fit setting cannot resume this journal.
  o.fit.generations = 10;
  o.run.resume = true;
  EXPECT_INVALID(run_head_study(o), "generations");
  fs::remove_all(dir);
}

TEST(HeadStudy, BadOptionsAndMissingDataAreNamed) {
  HeadStudyOptions o;
  o.heads = {"teapot"};
  EXPECT_INVALID(o.validate(), "unknown head 'teapot'");
  o.heads = {"assistive_male", "assistive_male"};
  EXPECT_INVALID(o.validate(), "given twice");
  o = {};
  o.camera_distance_m = 0.2;
  EXPECT_INVALID(o.validate(), "camera_distance_m");
  o = {};
  o.views = 3;
  EXPECT_INVALID(o.validate(), "views = 3");
  o = {};
  o.shared_data = fs::temp_directory_path() / "hemline_no_such_data";
  EXPECT_INVALID(run_head_trial(o, "assistive_male", 1), "does not exist");
  head::HeadFitOptions f;
  EXPECT_INVALID(apply_json(f, R"({"pixel_m": -1})", "opts"), "pixel_m");
  EXPECT_INVALID(apply_json(f, R"({"nose": 1})", "opts"), "unknown key 'nose'");
  apply_json(f, R"({"loss": "huber", "fit_bc": true})", "opts");
  EXPECT_EQ(f.loss, head::HeadLoss::Huber);
  EXPECT_TRUE(f.fit_bc);
  EXPECT_NE(to_json(f).find("\"loss\": \"huber\""), std::string::npos) << to_json(f);
}

}  // namespace
}  // namespace hemline::task
