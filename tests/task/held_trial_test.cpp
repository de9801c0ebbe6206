// The interactive detection and grasping trial in the simulated workcell: one full success
// (seed 3), a trial whose stages are scored consistently with the ground truth, the statuses,
// and bad settings.
#include "hemline/task/held_trial.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>

#include "hemline/core/error.hpp"
#include "hemline/sim/cell.hpp"
#include "hemline/sim/robot.hpp"
#include "test_util.hpp"

using namespace hemline;
using namespace hemline::task;

TEST(HeldTrial, KnitCapSeed3SucceedsStageByStage) {
  const HeldTrialSettings s = held_trial_settings(sim::GarmentKind::KnitCap);
  const HeldTrial t = run_held_trial(s, 3, true);
  // Initial grasp: v₁ pointed to the rim (width rule), the garment is off the table.
  EXPECT_TRUE(t.initial_ok) << to_string(t.initial_failure);
  EXPECT_TRUE(t.v1_towards_opening);
  EXPECT_TRUE(t.initial.found);
  EXPECT_GT(t.initial.width_v1_end, t.initial.width_other_end);
  // Detection: the cycle is the rim (both mean distances within 3 cm). All four frames find it
  // and agree: the trial's detection is the latest of them (frame 3), at the first look.
  EXPECT_TRUE(t.detected) << detection_failure_name(t);
  EXPECT_EQ(t.frames_ok, 4);
  EXPECT_EQ(t.support, 4);
  EXPECT_EQ(t.detection_frame, 3);
  EXPECT_EQ(t.looks, 1);
  ASSERT_EQ(t.frames.size(), 4U);
  for (std::size_t i = 0; i < t.frames.size(); ++i) {
    const HeldTrial::LookFrame& f = t.frames[i];
    EXPECT_EQ(f.look, 0);
    EXPECT_EQ(f.frame, static_cast<int>(i));
    EXPECT_TRUE(f.ok);
    EXPECT_LT(f.rim_error_m, s.rim_tolerance_m);
    ASSERT_EQ(f.agreement_m.size(), i);  // with each earlier ok frame
    for (double d : f.agreement_m) EXPECT_LE(d, s.look_agreement_m);
  }
  EXPECT_GT(t.rim_visible, 0.8);
  // Seen at a grazing angle (the rim's plane ~15° off the camera ray) and still found: the inside
  // of the cap shows as a depth jump.
  EXPECT_GE(t.rim_facing, 0.0);
  EXPECT_LE(t.rim_facing, 1.0);
  EXPECT_GE(t.rim_error_m, 0);
  EXPECT_LT(t.rim_error_m, s.rim_tolerance_m);
  EXPECT_LT(t.rim_coverage_m, s.rim_tolerance_m);
  // The detection frame's candidates, scored against the truth: the selected one is the rim.
  ASSERT_GE(t.selected_candidate, 0);
  ASSERT_LT(t.selected_candidate, static_cast<int>(t.candidates.size()));
  const auto& won = t.candidates[static_cast<std::size_t>(t.selected_candidate)];
  EXPECT_TRUE(won.length_ok);
  EXPECT_GE(won.rim_error_m, 0);
  EXPECT_LT(won.rim_error_m, s.rim_tolerance_m);
  EXPECT_LT(won.rim_coverage_m, s.rim_tolerance_m);
  // Boundary grasp by the other hand: a segment of ≈ 5 cm, pinched near the rim, held.
  ASSERT_TRUE(t.boundary.found) << t.boundary.message;
  EXPECT_NE(t.boundary.hand, t.initial.hand);
  EXPECT_NEAR(t.boundary.segment.length_m, 0.05, 0.01);
  EXPECT_TRUE(t.boundary_ok) << to_string(t.boundary_failure);
  EXPECT_LE(t.grasp_rim_distance_m, s.rim_reach_m);
  EXPECT_TRUE(t.success);
  // The kept frame and the truth for pictures; the JSON names every stage.
  ASSERT_TRUE(t.capture && t.detection && t.initial_capture);
  EXPECT_FALSE(t.truth_rim.empty());
  const auto j = nlohmann::json::parse(to_json(t));
  EXPECT_TRUE(j["success"].get<bool>());
  EXPECT_EQ(j["seed"].get<int>(), 3);
  for (const char* k : {"initial", "detection", "boundary"}) EXPECT_TRUE(j[k]["ok"].get<bool>());
  EXPECT_EQ(j["detection"]["frame"].get<int>(), t.detection_frame);
  EXPECT_EQ(j["detection"]["support"].get<int>(), 4);
  EXPECT_EQ(j["detection"]["frames"].size(), 4U);
}

TEST(HeldTrial, DrivesOnlyTheRobotAndTheCamera) {
  // The trial through robot::Robot and robot::DepthSensor alone, as on a real robot (no ground
  // truth: the opening's length given), moves the robot exactly as the scored run does.
  HeldTrialSettings s = held_trial_settings(sim::GarmentKind::KnitCap);
  s.detect_frames = 2;
  s.average_frames = 2;
  const HeldTrial scored = run_held_trial(s, 3);
  ASSERT_TRUE(scored.success) << detection_failure_name(scored);
  sim::Workcell w(held_trial_scene(s), 3);
  sim::CellRobot robot(w);
  sim::CellCamera camera(w);
  HeldCell cell{robot, camera, w.scene().table_half_size};
  EXPECT_INVALID(run_held_trial_on(s, cell, nullptr, 3), "the opening's length must be given");
  // The scored run's expected length: the cap's rim at rest (as placed in the workcell).
  const sim::Garment& g = w.garments().front().garment;
  double rest = 0;
  const auto& loop = g.openings.front().loop;
  for (std::size_t i = 0; i < loop.size(); ++i)
    rest += (g.mesh.vertices[loop[(i + 1) % loop.size()]] - g.mesh.vertices[loop[i]]).norm();
  s.held.expected_length_m = rest;
  const HeldTrial plain = run_held_trial_on(s, cell, nullptr, 3);
  EXPECT_FALSE(plain.scored);
  EXPECT_TRUE(scored.scored);
  EXPECT_TRUE(plain.success);
  EXPECT_EQ(plain.events, scored.events);
  EXPECT_EQ(plain.looks, scored.looks);
  EXPECT_EQ(plain.detection_frame, scored.detection_frame);
  auto jp = nlohmann::json::parse(to_json(plain)), js = nlohmann::json::parse(to_json(scored));
  EXPECT_EQ(jp["initial"]["grasp"], js["initial"]["grasp"]);
  EXPECT_EQ(jp["boundary"]["grasp"], js["boundary"]["grasp"]);
  EXPECT_DOUBLE_EQ(plain.rim_error_m, -1);  // nothing scored
  EXPECT_DOUBLE_EQ(plain.grasp_rim_distance_m, -1);
}

TEST(HeldTrial, ALookWhoseFramesDisagreeIsNotTheAnswer) {
  // Seed 5's first look: frames 1–3 find the rim, frame 0 a cycle 5 cm off it; the answer is the
  // latest of the three (support 3: the consensus, and the latest). Asked for 4 agreeing frames,
  // the robot looks again.
  HeldTrialSettings s = held_trial_settings(sim::GarmentKind::KnitCap);
  s.detect_retries = 1;
  const HeldTrial a = run_held_trial(s, 5);
  EXPECT_EQ(a.looks, 1);
  EXPECT_EQ(a.support, 3);
  EXPECT_EQ(a.detection_frame, 3);
  EXPECT_TRUE(a.detected) << detection_failure_name(a);
  ASSERT_EQ(a.frames.size(), 4U);
  // The disagreeing frame was wrong: its cycle misses part of the rim.
  EXPECT_GT(std::max(a.frames[0].rim_error_m, a.frames[0].rim_coverage_m), s.rim_tolerance_m);
  EXPECT_GT(a.frames[3].agreement_m.at(0), s.look_agreement_m);
  s.look_min_frames = 4;
  const HeldTrial b = run_held_trial(s, 5);
  EXPECT_EQ(b.looks, 2);
  ASSERT_EQ(b.frames.size(), 8U);
  EXPECT_EQ(b.frames[4].look, 1);
}

TEST(HeldTrial, TheRimsPointsOnItsNearLip) {
  // Seed 44's first look finds a cycle on the rim (its candidate points within 1 cm of it), but
  // stretches of the cycle run beside the rim's lip, where the depth within 2 px is the far
  // surface: with the thesis's p* its 1 cm points miss the rim by > 3 cm (a false positive);
  // with the depths chosen along the cycle within 2 … 4 px (the trial's) by < 1 cm.
  HeldTrialSettings s = held_trial_settings(sim::GarmentKind::KnitCap);
  EXPECT_EQ(s.held.depth_radius, 4);
  s.detect_retries = 0;
  const HeldTrial on = run_held_trial(s, 44);
  s.held.depth_radius = -1;
  const HeldTrial off = run_held_trial(s, 44);
  for (const HeldTrial* t : {&on, &off}) {
    ASSERT_GE(t->selected_candidate, 0);
    const auto& c = t->candidates[static_cast<std::size_t>(t->selected_candidate)];
    EXPECT_LT(c.rim_error_m, 0.01);
    EXPECT_LT(c.rim_coverage_m, s.rim_tolerance_m);
  }
  EXPECT_EQ(detection_failure_name(off), "false_positive");
  EXPECT_GT(off.rim_error_m, s.rim_tolerance_m);
  EXPECT_TRUE(on.detected) << detection_failure_name(on);
  EXPECT_LT(on.rim_error_m, 0.01);
}

TEST(HeldTrial, AShakeBeforeTheNextLookLetsTheCapHangAnew) {
  // Seed 34: no frame of the first look (the opening turned 30° to the free hand) nor of the
  // second (the hold turned +45°) finds the opening — the second ends with no cycle: the cap
  // hangs in folds that hide part of its rim. Lifted 10 cm and lowered, 0.25 s each way, before
  // the turn, the cap falls into a new hang, and the second look finds the rim (within 1 cm).
  HeldTrialSettings s = held_trial_settings(sim::GarmentKind::KnitCap);
  EXPECT_DOUBLE_EQ(s.retry_shake_m, 0.1);
  s.detect_retries = 1;
  const HeldTrial shaken = run_held_trial(s, 34);
  s.retry_shake_m = 0;
  const HeldTrial turned = run_held_trial(s, 34);
  EXPECT_EQ(turned.looks, 2);
  EXPECT_FALSE(turned.detected);
  EXPECT_EQ(detection_failure_name(turned), "no_cycle");
  EXPECT_EQ(shaken.looks, 2);
  EXPECT_TRUE(shaken.detected) << detection_failure_name(shaken);
  EXPECT_LT(shaken.rim_error_m, 0.01);
  EXPECT_TRUE(shaken.success);
}

TEST(HeldTrial, DeterministicAndScoredAgainstTheTruth) {
  HeldTrialSettings s = held_trial_settings(sim::GarmentKind::KnitCap);
  s.detect_frames = 1;
  s.average_frames = 2;
  const HeldTrial a = run_held_trial(s, 2), b = run_held_trial(s, 2);
  auto ja = nlohmann::json::parse(to_json(a)), jb = nlohmann::json::parse(to_json(b));
  ja["detection"].erase("detect_ms");  // wall time
  jb["detection"].erase("detect_ms");
  EXPECT_EQ(ja, jb);
  // A wrong expected length rejects every cycle: no match, never a success (one look).
  s.held.expected_length_m = 3.0;
  s.detect_retries = 0;
  const HeldTrial c = run_held_trial(s, 1);
  EXPECT_TRUE(c.initial_ok);
  EXPECT_FALSE(c.detected);
  EXPECT_EQ(detection_failure_name(c), "no_match");
  EXPECT_FALSE(c.success);
  EXPECT_FALSE(c.capture.has_value());  // not kept unless asked
  EXPECT_EQ(c.looks, 1);
  // Re-presentation: with nothing to find, every look is taken (the hold turned +45°, −45°).
  s.detect_retries = 2;
  const HeldTrial d = run_held_trial(s, 1);
  EXPECT_EQ(d.looks, 3);
  EXPECT_EQ(d.frames_ok, 0);
  EXPECT_EQ(detection_failure_name(d), "no_match");
  EXPECT_EQ(nlohmann::json::parse(to_json(d))["detection"]["looks"].get<int>(), 3);
}

TEST(HeldTrial, TShirtLikeGarmentIsAChildsShirtWithinReach) {
  // The T-shirt-like garment of the evaluation: the sweater pattern at a child's size, picked up
  // by the same initial grasp (the arms do not reach an adult's sweater spread on the table).
  HeldTrialSettings s = held_trial_settings(sim::GarmentKind::Sweater);
  EXPECT_DOUBLE_EQ(s.dims.at("chest_circumference"), 0.60);
  s.detect_retries = 0;  // the initial grasp is what this tests
  s.detect_frames = 1;
  s.average_frames = 1;
  const HeldTrial t = run_held_trial(s, 4);
  EXPECT_TRUE(t.initial_ok) << to_string(t.initial_failure);
  EXPECT_TRUE(t.v1_towards_opening);
}

TEST(HeldTrial, SceneCarriesTheGraspAndEdgeSettings) {
  HeldTrialSettings s = held_trial_settings(sim::GarmentKind::KnitCap);
  EXPECT_TRUE(held_trial_scene(s).grasp_touched_layer);  // the trial's default
  s.grasp_touched_layer = false;
  s.grasp_reach_m = 0.025;
  const sim::SceneDescription sc = held_trial_scene(s);
  EXPECT_FALSE(sc.grasp_touched_layer);
  EXPECT_DOUBLE_EQ(sc.grasp_reach, 0.025);
  EXPECT_DOUBLE_EQ(sc.finger_span, 0.07);           // the trial's default: d_grasp
  EXPECT_DOUBLE_EQ(s.held.edges.jump_factor, 0.0);  // the plain detector by default
  s.finger_span_m = 0;
  EXPECT_DOUBLE_EQ(held_trial_scene(s).finger_span, 0.0);
}

TEST(HeldTrial, SettingsJsonHoldsEachSetting) {
  // The record `hemline task held` keeps next to its trials (and compares on --resume): a change
  // of any one setting, nested ones included, changes it at the setting's name.
  const HeldTrialSettings base = held_trial_settings(sim::GarmentKind::KnitCap);
  const auto j0 = nlohmann::json::parse(to_json(base));
  EXPECT_EQ(j0["kind"], "knit_cap");
  EXPECT_DOUBLE_EQ(j0["retry_shake_m"].get<double>(), 0.1);
  EXPECT_TRUE(j0["held"]["roi"].is_null());
  const std::vector<std::pair<std::function<void(HeldTrialSettings&)>, std::string>> cases{
      {[](auto& s) { s.retry_shake_s = 0.5; }, "/retry_shake_s"},
      {[](auto& s) { s.dims["height"] = 0.2; }, "/dims/height"},
      {[](auto& s) { s.held.depth_radius = 6; }, "/held/depth_radius"},
      {[](auto& s) { s.held.edges.threshold = 0.7; }, "/held/edges/threshold"},
      {[](auto& s) {
         s.held.roi = PixelBox{1, 2, 3, 4};
       },
       "/held/roi"},
      {[](auto& s) { s.held.corners.sigma = 2; }, "/held/corners/sigma"},
      {[](auto& s) { s.held.extra_edges.emplace_back(); }, "/held/extra_edges"},
      {[](auto& s) { s.initial.opening_end = detect::OpeningEnd::Narrower; },
       "/initial/opening_end"},
      {[](auto& s) { s.boundary.seed = 7; }, "/boundary/seed"},
      {[](auto& s) { s.hold_position.z() = 0.4; }, "/hold_position/2"},
      {[](auto& s) { s.look_min_frames = 2; }, "/look_min_frames"},
  };
  for (const auto& [set, at] : cases) {
    HeldTrialSettings s = base;
    set(s);
    const auto j = nlohmann::json::parse(to_json(s));
    const auto diff = nlohmann::json::diff(j0, j);
    ASSERT_EQ(diff.size(), 1u) << at << ": " << diff.dump();
    EXPECT_EQ(diff[0]["path"].get<std::string>().rfind(at, 0), 0u) << diff.dump();
  }
}

TEST(HeldTrial, BadSettings) {
  // Each bad setting alone (on the defaults) is rejected, naming it.
  const std::vector<std::pair<std::function<void(HeldTrialSettings&)>, std::string>> cases{
      {[](auto& s) { s.spacing = 0; }, "spacing"},
      {[](auto& s) {
         s.hold_position = {0, 0, 0.05};
       },
       "hold position"},
      {[](auto& s) { s.finger_span_m = -0.01; }, "finger span"},
      {[](auto& s) { s.detect_retries = 9; }, "detect retries 9"},
      {[](auto& s) { s.retry_turn_deg = 100; }, "retry turn"},
      {[](auto& s) { s.retry_shake_m = 0.5; }, "retry shake 0.5"},
      {[](auto& s) { s.retry_shake_m = -0.1; }, "retry shake -0.1"},
      {[](auto& s) { s.retry_shake_s = 0; }, "retry shake time 0"},
      {[](auto& s) { s.face_turn_deg = 120; }, "face turn"},
      {[](auto& s) { s.opening = "sleeve"; }, "no opening 'sleeve'"},
      {[](auto& s) { s.detect_frames = 0; }, "detection"},
      {[](auto& s) { s.edge_on_facing = 1.5; }, "edge-on facing 1.5"},
      {[](auto& s) { s.look_min_frames = 0; }, "look_min_frames 0"},
      {[](auto& s) { s.look_min_frames = 5; },
       "look_min_frames 5 must lie in [1, detect_frames = 4]"},
      {[](auto& s) { s.look_agreement_m = 0; }, "look agreement 0"},
      {[](auto& s) { s.consensus_frames = 0; }, "consensus_frames 0"},
  };
  for (const auto& [set, what] : cases) {
    HeldTrialSettings s;
    set(s);
    EXPECT_INVALID(run_held_trial(s, 1), what);
  }
}

TEST(HeldTrial, ApproachTowardsTheRobotIsReachableOnlyOverTheRearHalf) {
  // Why the hold position sits at x = −0.12: the boundary grasp's approach points away from the
  // camera (at +x), i.e. at the robot; the left arm reaches that at x ≤ 0 but not at x ≥ 0.2.
  const sim::SceneDescription sc = sim::default_scene();
  auto reach = [&](double x) {
    auto r = sim::SimRobot::from_urdf_file(sim::default_urdf(), sc.robot_base, sc.robot_joints);
    return r
        .place_hand(robot::Hand::Left, robot::grasp_pose({x, 0.05, 0.3}, {-1, 0, 0}, {0, 0, -1}))
        .reached;
  };
  EXPECT_TRUE(reach(-0.1));
  EXPECT_TRUE(reach(0.0));
  EXPECT_FALSE(reach(0.2));
  EXPECT_FALSE(reach(0.3));
}
