#include "hemline/sim/workcell.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "hemline/core/error.hpp"
#include "hemline/io/image_io.hpp"
#include "hemline/io/sequence.hpp"
#include "hemline/sim/script.hpp"
#include "test_util.hpp"

using namespace hemline;
using namespace hemline::sim;
namespace fs = std::filesystem;
using nlohmann::json;

using test::temp_dir;

TEST(Workcell, DefaultSceneHasEverythingTheThesisSetupHas) {
  Workcell w(default_scene(), 0);
  w.step(0.5);  // the cap settles
  const auto& n = w.object_names();
  for (const char* name : {"table", "robot", "head", "stand", "rod", "basket", "candy", "cap"})
    EXPECT_NE(std::find(n.begin(), n.end(), name), n.end()) << name;
  // The Kinect: 45° down at the table from 1.1 m.
  const Eigen::Vector3d eye = w.kinect().camera().X_world_camera().translation();
  EXPECT_NEAR(eye.z(), 1.1 * std::sqrt(0.5), 1e-9);
  KinectCapture c;
  w.capture(1, c);
  // Every object is seen (ids in the label image) and the cloud is in the world frame.
  std::set<std::uint32_t> seen(c.truth.object_id.pixels().begin(),
                               c.truth.object_id.pixels().end());
  for (std::size_t id = 1; id < n.size(); ++id)
    EXPECT_TRUE(seen.count(static_cast<std::uint32_t>(id))) << n[id];
  const std::uint32_t cap = static_cast<std::uint32_t>(n.size() - 1);
  int cap_pixels = 0, rim_pixels = 0;
  std::vector<float> z;
  for (std::size_t i = 0; i < c.truth.object_id.size(); ++i) {
    if (c.truth.object_id.pixels()[i] != cap) continue;
    ++cap_pixels;
    EXPECT_GT(c.truth.element_id.pixels()[i], 0U);
    rim_pixels += c.truth.part_id.pixels()[i] == 1;
    if (std::isfinite(c.frame.cloud.xyz()[i].z())) z.push_back(c.frame.cloud.xyz()[i].z());
  }
  EXPECT_GT(cap_pixels, 2000);
  EXPECT_GT(rim_pixels, 20);
  // Spread flat on the table: the measured cap (noise ≈ 2 mm at 1.1 m) lies 0–2.5 cm high.
  std::sort(z.begin(), z.end());
  ASSERT_GT(z.size(), 1000U);
  EXPECT_NEAR(z[z.size() / 2], 0.012, 0.008);
  EXPECT_GT(z[z.size() / 50], -0.01);
  EXPECT_LT(z[z.size() * 49 / 50], 0.035);
}

TEST(Workcell, CandySettlesInTheBasket) {
  Workcell w(default_scene(), 3);
  w.step(1.0);
  const auto& b = default_scene().objects[3];
  ASSERT_EQ(b.name, "basket");
  for (const auto& x : w.candy_positions()) {
    EXPECT_NEAR(x.x(), 0.2, 0.08);
    EXPECT_NEAR(x.y(), -0.32, 0.06);
    EXPECT_GT(x.z(), 0.0);
    EXPECT_LT(x.z(), 0.1);
  }
}

TEST(Workcell, UnreachableGoalsAreRefusedAndTheArmStaysPut) {
  Workcell w(default_scene(), 0);
  SimRobot& r = w.robot();
  const robot::JointState before = r.joint_state();
  const robot::MotionResult m =
      r.move_hand(robot::Hand::Left, robot::grasp_pose({2.0, 0, 0}, {0, 0, -1}, {1, 0, 0}), 1.0);
  EXPECT_FALSE(m.accepted);
  EXPECT_NE(m.message.find("cannot reach"), std::string::npos) << m.message;
  // reachable() is the same test, and moves nothing.
  EXPECT_FALSE(
      r.reachable(robot::Hand::Left, robot::grasp_pose({2.0, 0, 0}, {0, 0, -1}, {1, 0, 0})));
  const Eigen::Isometry3d near = robot::grasp_pose(
      r.hand_pose(robot::Hand::Left).translation() + Eigen::Vector3d(0.05, 0, -0.05), {0, 0, -1},
      {1, 0, 0});
  EXPECT_TRUE(r.reachable(robot::Hand::Left, near));
  EXPECT_EQ(r.joint_state(), before);
  EXPECT_FALSE(r.hand_moving(robot::Hand::Left));
  w.step(0.2);
  EXPECT_EQ(r.joint_state(), before);
  Eigen::Isometry3d nan_pose = Eigen::Isometry3d::Identity();
  nan_pose.translation().x() = NAN;
  EXPECT_THROW(r.move_hand(robot::Hand::Left, nan_pose, 1.0), InvalidArgument);
  EXPECT_THROW(r.reachable(robot::Hand::Left, nan_pose), InvalidArgument);
  EXPECT_THROW(r.move_hand(robot::Hand::Left, r.hand_pose(robot::Hand::Left), 0.0),
               InvalidArgument);
  EXPECT_THROW(w.step(-1), InvalidArgument);
  EXPECT_THROW(w.garment("sock"), InvalidArgument);
  EXPECT_THROW(w.garment_point("cap", "neck"), InvalidArgument);
}

TEST(Workcell, MotionsAreStraightAndPosturesMoveTheFingers) {
  Workcell w(default_scene(), 0);
  SimRobot& r = w.robot();
  const Eigen::Vector3d a = r.hand_pose(robot::Hand::Right).translation();
  const Eigen::Vector3d b = a + Eigen::Vector3d(0.15, 0.05, -0.1);
  ASSERT_TRUE(
      r.move_hand(robot::Hand::Right, robot::grasp_pose(b, {0, 0, -1}, {1, 0, 0}), 1.0).accepted);
  double off_line = 0;
  while (r.hand_moving(robot::Hand::Right)) {
    w.step(1.0 / 60);
    const Eigen::Vector3d p = r.hand_pose(robot::Hand::Right).translation();
    const Eigen::Vector3d d = (b - a).normalized();
    off_line = std::max(off_line, (p - a - (p - a).dot(d) * d).norm());
  }
  EXPECT_LT(off_line, 1e-3);
  EXPECT_LT((r.hand_pose(robot::Hand::Right).translation() - b).norm(), 1e-3);
  EXPECT_TRUE(r.motion_error(robot::Hand::Right).empty());
  // Postures: the ring finger is curled in pre-grasp and stretched in post-grasp.
  const std::string rf = "rh_rf_j2";
  r.set_posture(robot::Hand::Right, robot::HandPosture::PreGrasp);
  const double curled = r.joint_state().at(rf);
  r.set_posture(robot::Hand::Right, robot::HandPosture::PostGrasp);
  EXPECT_GT(curled, r.joint_state().at(rf) + 0.5);
  // Every joint stays within its limits.
  for (const auto& j : r.model().joints()) {
    EXPECT_GE(r.joint_state().at(j.name), j.lower - 1e-9) << j.name;
    EXPECT_LE(r.joint_state().at(j.name), j.upper + 1e-9) << j.name;
  }
}

TEST(Workcell, FreeMovesInterpolateTheJointsToAnIkSolution) {
  Workcell w(default_scene(), 0);
  SimRobot& r = w.robot();
  const robot::JointState q0 = r.joint_state();
  const Eigen::Isometry3d goal = robot::grasp_pose(
      r.hand_pose(robot::Hand::Left).translation() + Eigen::Vector3d(0.2, -0.1, -0.1), {0, 0, -1},
      {0, 1, 0});
  ASSERT_TRUE(r.move_hand_free(robot::Hand::Left, goal, 1.0).accepted);
  w.step(0.5);  // half way in time = half way in every joint (smoothstep(½) = ½)
  const robot::JointState mid = r.joint_state();
  w.settle_motions();
  const robot::JointState q1 = r.joint_state();
  EXPECT_TRUE(r.motion_error(robot::Hand::Left).empty());
  EXPECT_LT((r.hand_pose(robot::Hand::Left).translation() - goal.translation()).norm(), 1e-3);
  EXPECT_LT(Eigen::AngleAxisd(r.hand_pose(robot::Hand::Left).linear().transpose() * goal.linear())
                .angle(),
            1e-2);
  int moved = 0;
  for (const auto& [name, a] : q0) {
    EXPECT_NEAR(mid.at(name), 0.5 * (a + q1.at(name)), 1e-9) << name;
    moved += std::abs(q1.at(name) - a) > 1e-6;
    EXPECT_EQ(name.rfind("rh_", 0) == 0 ? q1.at(name) : a, a) << name;  // the right arm stays
  }
  EXPECT_GE(moved, 3);
  // Refused like move_hand: unreachable, non-finite, non-positive duration.
  EXPECT_FALSE(r.move_hand_free(robot::Hand::Left,
                                robot::grasp_pose({2.0, 0, 0}, {0, 0, -1}, {1, 0, 0}), 1.0)
                   .accepted);
  EXPECT_EQ(r.joint_state(), q1);
  EXPECT_THROW(r.move_hand_free(robot::Hand::Left, goal, 0.0), InvalidArgument);
}

// robot.cloth_contact: the named primitives push the cloth out of their volume; other links
// pass through it. The right hand, fingers down, is lowered onto the knit cap lying on the table.
TEST(Workcell, ContactLinksPushTheClothAside) {
  auto deepest = [](bool contact) {
    SceneDescription sc = default_scene();
    sc.cloth_contact = contact ? "^rh_" : "";
    Workcell w(sc, 0);
    w.step(1.0);  // the cap settles
    const Eigen::Vector3d c = w.garment_point(w.garments().front().name);
    SimRobot& r = w.robot();
    r.set_posture(robot::Hand::Right, robot::HandPosture::PostGrasp);  // fingers stretched
    EXPECT_TRUE(r.move_hand(robot::Hand::Right,
                            robot::grasp_pose({c.x(), c.y(), 0.12}, {0, 0, -1}, {1, 0, 0}), 0.5)
                    .accepted);
    w.settle_motions();
    EXPECT_TRUE(r.move_hand(robot::Hand::Right,
                            robot::grasp_pose({c.x(), c.y(), 0.015}, {0, 0, -1}, {1, 0, 0}), 1.0)
                    .accepted);
    w.settle_motions();
    w.step(0.1);
    double depth = 0;  // deepest penetration of a particle into a hand primitive (m)
    for (const auto& p : r.collision_primitives()) {
      if (p.description.rfind("rh_", 0) != 0) continue;
      const auto shape = primitive_shape(p);
      if (!shape) continue;
      for (const auto& x : w.garments().front().cloth->positions())
        depth = std::max(depth, -closest_surface_point(*shape, x).distance);
    }
    return depth;
  };
  EXPECT_GT(deepest(false), 0.005);  // the fingers go through the cap
  EXPECT_LT(deepest(true), 0.002);   // the cap is pushed aside (within the solver's slack)
  SceneDescription sc = default_scene();
  sc.cloth_contact = "^no_such_link";
  EXPECT_INVALID(Workcell(sc, 0), "matches no collision primitive");
  EXPECT_INVALID(parse_scene(R"({"robot": {"cloth_contact": "(("}})", "s.json"), "cloth_contact");
  EXPECT_INVALID(parse_scene(R"({"robot": {"cloth_contact": 3}})", "s.json"), "cloth_contact");
}

// The issue's recording: the knit cap picked up from the table by one hand, loaded back.
TEST(Workcell, RecordsTheKnitCapPickupAndLoadsItBack) {
  Workcell w(default_scene(), 0);
  Script s = default_pickup_script();
  s.fps = 4;
  const fs::path dir = temp_dir("pickup");
  RecordOptions o;
  o.preview_every = 8;
  int progress_calls = 0;
  o.progress = [&](int, double, double) { ++progress_calls; };
  const RecordSummary r = record_sequence(w, s, dir, o);
  EXPECT_TRUE(r.events.empty()) << r.events.front();
  EXPECT_GE(r.frames, static_cast<int>(s.nominal_duration() * s.fps));
  EXPECT_EQ(progress_calls, r.frames);
  // The cap hangs from the left hand: its rim is lifted, the grasp holds.
  const Eigen::Vector3d rim = w.garment_point("cap", "rim");
  EXPECT_GT(rim.z(), 0.25);
  ASSERT_FALSE(w.grasps(robot::Hand::Left).empty());
  EXPECT_TRUE(w.garments()[0].cloth->grasp_status(w.grasps(robot::Hand::Left)[0].grasp).active);

  const io::SequenceReader seq(dir);
  ASSERT_EQ(static_cast<int>(seq.size()), r.frames);
  EXPECT_EQ(seq.camera().intrinsics(), w.kinect().camera().intrinsics());
  EXPECT_TRUE(seq.camera().X_world_camera().isometry().isApprox(
      w.kinect().camera().X_world_camera().isometry(), 1e-12));
  const Frame last = seq.frame(seq.size() - 1);
  EXPECT_EQ(last.cloud.width(), 640);
  EXPECT_NEAR(last.time_s, r.sim_time, 0.26);
  const json meta = json::parse(seq.entry(seq.size() - 1).meta_json);
  EXPECT_EQ(meta.at("hands").at("left").at("posture"), "post_grasp");
  EXPECT_EQ(meta.at("joints").size(), w.robot().joint_state().size());
  const LabelImage objects =
      io::read_label_png(dir / meta.at("labels").at("objects").get<std::string>());
  EXPECT_EQ(objects.width(), 640);
  EXPECT_TRUE(fs::exists(dir / "000000_preview.png"));
  EXPECT_TRUE(fs::exists(dir / "record.json"));
  // The lifted cap is seen above the table.
  int high = 0;
  for (std::size_t i = 0; i < objects.size(); ++i)
    if (objects.pixels()[i] == w.garments()[0].object_id &&
        std::isfinite(last.cloud.xyz()[i].z()) && last.cloud.xyz()[i].z() > 0.1)
      ++high;
  EXPECT_GT(high, 200);

  // Resume: cut the sequence to 3 frames; resuming re-simulates and writes the rest, identical.
  json sj = json::parse(std::ifstream(dir / "sequence.json"));
  const std::string last_cloud = sj["frames"].back()["cloud"];
  std::ifstream f0(dir / last_cloud, std::ios::binary);
  const std::string before((std::istreambuf_iterator<char>(f0)), {});
  sj["frames"].erase(sj["frames"].begin() + 3, sj["frames"].end());
  std::ofstream(dir / "sequence.json") << sj.dump();
  Workcell w2(default_scene(), 0);
  RecordOptions o2;
  o2.resume = true;
  o2.preview_every = 0;
  const RecordSummary r2 = record_sequence(w2, s, dir, o2);
  EXPECT_EQ(r2.resumed, 3);
  EXPECT_EQ(r2.frames, r.frames);
  std::ifstream f1(dir / last_cloud, std::ios::binary);
  const std::string after((std::istreambuf_iterator<char>(f1)), {});
  EXPECT_EQ(before, after);  // deterministic
  // Without resume, an existing sequence is refused.
  Workcell w3(default_scene(), 0);
  EXPECT_THROW(record_sequence(w3, s, dir, {}), InvalidArgument);
  fs::remove_all(dir);
}

TEST(Workcell, SceneJsonIsStrict) {
  EXPECT_INVALID(parse_scene(R"({"tabel": {}})", "s.json"), "allowed: table");
  EXPECT_INVALID(parse_scene(R"({"objects": [{"type": "teapot"}]})", "s.json"),
                 "unknown object type 'teapot'");
  EXPECT_INVALID(parse_scene(R"({"garments": [{"kind": "scarf"}]})", "s.json"), "scarf");
  EXPECT_INVALID(
      parse_scene(R"({"objects": [{"type": "sphere", "center": [0, 0], "radius": 1}]})", "s.json"),
      "'center' must be an array of 3");
  EXPECT_INVALID(
      parse_scene(R"({"objects": [{"type": "sphere", "center": [0, 0, 0], "radius": -1}]})",
                  "s.json"),
      "");
  EXPECT_INVALID(parse_scene(R"({"objects": [{"name": "cap", "type": "sphere", "center": [0, 0, 1],
                            "radius": 0.1}], "garments": [{"kind": "knit_cap", "name": "cap"}]})",
                             "s.json"),
                 "used twice");
  EXPECT_INVALID(parse_scene("{", "s.json"), "malformed JSON");
  EXPECT_INVALID(parse_scene(R"({"robot": {"grasp_touched_layer": "yes"}})", "s.json"),
                 "grasp_touched_layer");
  EXPECT_INVALID(parse_scene(R"({"robot": {"finger_span": -0.01}})", "s.json"), "finger_span");
  EXPECT_DOUBLE_EQ(parse_scene(R"({"robot": {"finger_span": 0.07}})", "s.json").finger_span, 0.07);
  EXPECT_TRUE(
      parse_scene(R"({"robot": {"grasp_touched_layer": true}})", "s.json").grasp_touched_layer);
  EXPECT_INVALID(
      parse_scene(R"({"objects": [{"type": "mesh", "file": "nope.obj", "position": [0, 0, 0]}]})",
                  "s.json"),
      "");
  // A valid scene with every object type, no robot.
  const SceneDescription s = parse_scene(R"({
      "table": {"half_size": [0.5, 0.5], "texture": {"kind": "patches", "scale": 0.05}},
      "kinect": {"distance": 1.2, "noise": false},
      "robot": false,
      "objects": [{"name": "h", "type": "ellipsoid", "center": [0, 0, 0.1], "radii": [0.07, 0.09, 0.1]},
                  {"type": "cylinder", "a": [0.2, 0, 0], "b": [0.2, 0, 0.2], "radius": 0.02},
                  {"type": "capsule", "a": [0.3, 0, 0.02], "b": [0.3, 0.2, 0.02], "radius": 0.02},
                  {"type": "box", "center": [-0.2, 0, 0.05], "size": [0.1, 0.1, 0.1], "yaw_deg": 20},
                  {"type": "sphere", "center": [-0.3, 0.2, 0.05], "radius": 0.05},
                  {"type": "basket", "center": [0, 0.3, 0.04], "size": [0.16, 0.12, 0.08]}],
      "candy": {"count": 3, "center": [0, 0.3, 0.1], "half_size": [0.03, 0.02, 0.01]},
      "garments": [{"name": "sock", "kind": "stocking", "position": [0, -0.25], "spacing": 0.02}]})",
                                         "s.json");
  Workcell w(s, 1);
  EXPECT_FALSE(w.has_robot());
  EXPECT_THROW(w.robot(), InvalidArgument);
  w.step(0.05);
  KinectCapture c;
  w.capture(0, c);
  EXPECT_EQ(c.frame.depth.width(), 640);
}

TEST(Workcell, ScriptJsonIsStrict) {
  EXPECT_INVALID(parse_script(R"({"actions": [{"action": "jump"}]})", "a.json"),
                 "allowed: wait, move, posture");
  EXPECT_INVALID(parse_script(R"({"actions": [{"action": "move", "hand": "left"}]})", "a.json"),
                 "exactly one of");
  EXPECT_INVALID(
      parse_script(R"({"actions": [{"action": "posture", "hand": "middle", "posture": "grasp"}]})",
                   "a.json"),
      "allowed: left, right");
  EXPECT_INVALID(
      parse_script(R"({"actions": [{"action": "wait", "duration": 1, "speed": 2}]})", "a.json"),
      "unknown key 'speed'");
  EXPECT_INVALID(parse_script(R"({"fps": 0, "actions": []})", "a.json"), "");
  EXPECT_INVALID(
      parse_script(R"({"actions": [{"action": "move", "hand": "left", "position": [0, 0, 0],
                              "approach": [0, 0, 1], "orientation": [0, 0, 2]}]})",
                   "a.json"),
      "parallel");
  const Script s = parse_script(R"({"fps": 5, "actions": [
      {"action": "wait", "duration": 0.2},
      {"action": "posture", "hand": "right", "posture": "grasp"},
      {"action": "move", "hand": "right", "position": [5, 0, 0], "duration": 0.5}]})",
                                "a.json");
  EXPECT_EQ(s.actions.size(), 3U);
  // The unreachable move is refused, recorded as an event, and the script goes on.
  Workcell w(default_scene(), 0);
  const fs::path dir = temp_dir("refused");
  RecordOptions o;
  o.preview_every = 0;
  const RecordSummary r = record_sequence(w, s, dir, o);
  ASSERT_EQ(r.events.size(), 1U);
  EXPECT_NE(r.events[0].find("move refused"), std::string::npos);
  fs::remove_all(dir);
}

namespace hemline::sim {
namespace {

TEST(Workcell, SceneMeshesTurnUprightByTheirUpAndFrontAxes) {
  // A box 2 × 6 × 4 cm along the file's x, y, z; the file's +y is up, its +z the front.
  const fs::path dir = fs::temp_directory_path() / "hemline_scene_mesh_axes";
  fs::create_directories(dir);
  {
    std::ofstream f(dir / "box.obj");
    for (int i = 0; i < 8; ++i)
      f << "v " << (i & 1 ? 0.02 : 0.0) << " " << (i & 2 ? 0.06 : 0.0) << " "
        << (i & 4 ? 0.04 : 0.0) << "\n";
    for (const char* t : {"1 2 4", "1 4 3", "5 7 8", "5 8 6", "1 5 6", "1 6 2", "3 4 8", "3 8 7",
                          "1 3 7", "1 7 5", "2 6 8", "2 8 4"})
      f << "f " << t << "\n";
  }
  auto bounds = [&](const std::string& extra) {
    const SceneDescription s = parse_scene(
        R"({"objects": [{"name": "b", "type": "mesh", "file": "box.obj", "position": [0.1, 0.2, 0.3])" +
            extra + "}]}",
        "s.json", dir);
    return std::get<MeshShape>(s.objects.back().shapes.front()).collider->mesh().bounds();
  };
  Eigen::AlignedBox3d b = bounds("");  // as in the file
  EXPECT_NEAR(b.sizes().x(), 0.02, 1e-12);
  EXPECT_NEAR(b.sizes().z(), 0.04, 1e-12);
  b = bounds(R"(, "up": "+y", "front": "+z")");
  EXPECT_NEAR(b.sizes().x(), 0.04, 1e-12);  // the file's z is the world's x (front)
  EXPECT_NEAR(b.sizes().y(), 0.02, 1e-12);  // its x is lateral
  EXPECT_NEAR(b.sizes().z(), 0.06, 1e-12);  // its y is up
  EXPECT_NEAR(b.min().z(), 0.3, 1e-12);     // the bottom centre at the position
  EXPECT_NEAR(b.center().x(), 0.1, 1e-12);
  EXPECT_INVALID(bounds(R"(, "up": "+w")"), "must be one of +x");
  EXPECT_INVALID(bounds(R"(, "up": "+y", "front": "-y")"), "different axes");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace hemline::sim
