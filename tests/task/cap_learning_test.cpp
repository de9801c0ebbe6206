#include "hemline/task/cap_learning.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <numbers>
#include <vector>

#include "test_util.hpp"

namespace hemline::task {
namespace {

using nlohmann::json;

CapHeadOptions ellipsoid_head() {
  CapHeadOptions h;
  h.head = "ellipsoid";
  return h;
}

std::vector<double> constant(double phi) {
  return std::vector<double>(6, phi);
}

// The thesis's two failure types appear where it says: hands far down the sides slip early
// (too much contact), and a path over the top puts the cap on (measured on the ellipsoid head:
// φ = 0.3 slips at θ ≈ 0.6, φ ≥ 1.1 is firm). The slip's θ is on the path, the objective the
// shaped one of eq. 6.9; a firm cap earns −r_success.
TEST(CapLearning, LowPathsSlipAndHighPathsPutTheCapOnTheEllipsoidHead) {
  const CapScene scene = make_cap_scene(ellipsoid_head(), 1);
  ASSERT_TRUE(scene.ok());
  EXPECT_FALSE(scene.fitted);
  const CapEpisodeOptions o;
  const CapPolicyEpisode low = run_cap_policy_episode(scene, o, constant(0.3), 1);
  EXPECT_EQ(low.result, CapResult::Failed);
  EXPECT_EQ(low.failure, CapFailure::Slipped);
  EXPECT_GT(low.theta_fail, 0.0);
  EXPECT_LT(low.theta_fail, std::numbers::pi);
  const double contact = std::numbers::pi / 2 * (1 - low.contact_share);
  EXPECT_NEAR(low.value, o.c_contact * contact - (1 - o.c_contact) * low.theta_fail, 1e-12);
  const CapPolicyEpisode high = run_cap_policy_episode(scene, o, constant(1.3), 1);
  ASSERT_TRUE(high.firm()) << to_json(high);
  EXPECT_EQ(high.value, high.result == CapResult::Perfect ? -o.r_perfect : -o.r_successful);
  EXPECT_GT(high.min_hand_clearance, 0.0);  // no hand–head collision
  EXPECT_GT(high.contact_share, 0.0);
}

TEST(CapLearning, ControlPointsOutsideTheHeadCentricLimitsAreRefused) {
  const CapScene scene = make_cap_scene(ellipsoid_head(), 1);
  EXPECT_INVALID(run_cap_policy_episode(scene, {}, constant(1.7), 1), "outside the head-centric");
  EXPECT_INVALID(run_cap_policy_episode(scene, {}, constant(-0.1), 1), "outside the head-centric");
  EXPECT_INVALID(run_cap_policy_episode(scene, {}, std::vector<double>(3, 1.0), 1),
                 "at least 4 needed");
  CapEpisodeOptions bad;
  bad.grip_force = 0;
  EXPECT_INVALID(run_cap_policy_episode(scene, bad, constant(1.0), 1), "grip_force");
}

TEST(CapLearning, AFailedHeadFitEndsTheEpisodeAsNoHeadNeverASuccess) {
  CapScene scene = make_cap_scene(ellipsoid_head(), 1);
  scene.fit_status = head::HeadFitStatus::NoFace;
  const CapPolicyEpisode e = run_cap_policy_episode(scene, {}, constant(1.3), 1);
  EXPECT_EQ(e.result, CapResult::NoHead);
  EXPECT_FALSE(e.firm());
  EXPECT_EQ(json::parse(to_json(e))["result"], "no_head");
}

// A session on the ellipsoid head from φ_init = 1.4 (firm there): the first generation is mostly
// firm, so the thesis's stop rule ends it after λ = 9 episodes; the evaluation runs the mean.
TEST(CapLearning, ASessionStopsByTheThesisRuleAndEvaluatesTheLearnedPolicy) {
  CapLearningOptions o;
  o.head = ellipsoid_head();
  o.evaluation_runs = 1;
  const CapSession s = run_cap_learning_session(o, 3);
  ASSERT_TRUE(s.learned);
  EXPECT_EQ(s.episodes, 9);
  ASSERT_EQ(s.generations.size(), 1u);
  EXPECT_EQ(s.policy, s.generations.back().mean);
  ASSERT_EQ(s.evaluation.size(), 1u);
  const json j = json::parse(to_json(s));
  EXPECT_EQ(j["generations"][0]["episodes"].size(), 9u);
  EXPECT_EQ(j["counts"]["perfect"].get<int>() + j["counts"]["successful"].get<int>() +
                j["counts"]["failed"].get<int>(),
            1);
}

// On the scan (the default head) the estimate is the head fit's, not the truth.
TEST(CapLearning, TheScanHeadIsFittedFromTheVirtualKinect) {
  HEMLINE_REQUIRE_SHARED_DATA(data);
  CapHeadOptions h;
  h.shared_data = data;
  const CapScene scene = make_cap_scene(h, 1);
  ASSERT_TRUE(scene.ok()) << scene.fit_reason;
  EXPECT_TRUE(scene.fitted);
  EXPECT_LT(scene.fit_rmsd_mm, 5.0);
  EXPECT_GT(scene.crown.z(), scene.estimate.center.z());
}

// A head without a bust stands so low that the hanging cap would start inside the table: refused
// with what to do, not simulated into an explosion.
TEST(CapLearning, AHeadTooLowForTheHangingCapIsRefused) {
  CapHeadOptions h = ellipsoid_head();
  h.ellipsoid_center_z = 0.15;
  const CapScene scene = make_cap_scene(h, 1);
  EXPECT_INVALID(run_cap_policy_episode(scene, {}, constant(1.3), 1), "reaches the table");
}

}  // namespace
}  // namespace hemline::task
