#include "hemline/robot/model.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include <fstream>

#include "test_util.hpp"

namespace hemline::robot {

namespace {
const std::string kUrdf = std::string(HEMLINE_SOURCE_DIR) + "/data/robot/bimanual.urdf";
}

TEST(RobotModel, BimanualUrdfHas123RobotPrimitivesAnd44Joints) {
  const RobotModel r = RobotModel::from_urdf_file(kUrdf);
  EXPECT_EQ(r.name(), "hemline_bimanual");
  EXPECT_EQ(r.root_link(), "base");
  EXPECT_EQ(r.joints().size(), 44u);
  const auto prims = r.collision_primitives(r.zero_positions());
  ASSERT_EQ(prims.size(), 124u);
  int robot = 0, capsules = 0;
  for (const auto& p : prims) {
    robot += p.description.rfind("base", 0) == 0 ? 0 : 1;
    capsules += p.type == PrimitiveType::kCapsule;
  }
  EXPECT_EQ(robot, 123);
  EXPECT_EQ(capsules, 30);  // 15 phalanges per hand
}

TEST(RobotModel, ForwardKinematicsOfAKnownChain) {
  const std::string urdf = R"(<robot name="two">
  <link name="base"/>
  <link name="a"><collision><origin xyz="0 0 0.25"/><geometry><capsule radius="0.05" length="0.4"/></geometry></collision></link>
  <link name="b"><collision name="tip"><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0 1"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.5"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
</robot>)";
  const RobotModel r = RobotModel::from_urdf_string(urdf, "two.urdf");
  // j1 = 90° about y: link a's z axis points along world +x; b sits 0.5 further along it.
  const auto poses = r.link_poses({{"j1", M_PI / 2}, {"j2", 0.0}});
  EXPECT_NEAR((poses.at("b").translation() - Eigen::Vector3d(0.5, 0, 1)).norm(), 0, 1e-12);
  const auto prims = r.collision_primitives({{"j1", M_PI / 2}, {"j2", 0.3}});
  EXPECT_EQ(prims[0].type, PrimitiveType::kCapsule);
  EXPECT_EQ(prims[0].description, "a_c0");
  EXPECT_EQ(prims[1].description, "tip");
  EXPECT_NEAR((prims[0].X_world_primitive.translation() - Eigen::Vector3d(0.25, 0, 1)).norm(), 0,
              1e-12);
  EXPECT_DOUBLE_EQ(prims[0].extents.z(), 0.5);
}

TEST(RobotModel, JointErrorsNameTheJoint) {
  const RobotModel r = RobotModel::from_urdf_file(kUrdf);
  auto q = r.zero_positions();
  q["la_j9"] = 0;
  EXPECT_INVALID(r.link_poses(q), "joint 'la_j9' is not a movable joint of the URDF");
  q = r.zero_positions();
  q.erase("rh_ff_j2");
  EXPECT_INVALID(r.link_poses(q), "joint positions missing for: rh_ff_j2");
  q = r.zero_positions();
  q["la_j2"] = 3.0;
  EXPECT_INVALID(r.link_poses(q), "'la_j2' = 3 is outside its limits");
  q["la_j2"] = std::nan("");
  EXPECT_INVALID(r.link_poses(q), "not finite");
}

TEST(RobotModel, MeshCollisionsBecomeOrientedBoxesAndBadUrdfsAreErrors) {
  const auto dir = test::temp_dir("urdf");
  // The 8 corners of a 0.2 x 0.1 x 0.05 box: PCA finds its axes exactly.
  std::ofstream(dir / "m.obj")
      << "v 0 0 0\nv 0.2 0 0\nv 0 0.1 0\nv 0.2 0.1 0\nv 0 0 0.05\nv 0.2 0 0.05\nv 0 0.1 0.05\n"
         "v 0.2 0.1 0.05\nf 1 2 3\n";
  std::ofstream(dir / "r.urdf")
      << R"(<robot name="m"><link name="base"><collision><origin xyz="1 0 0"/>
    <geometry><mesh filename="m.obj" scale="2 2 2"/></geometry></collision></link></robot>)";
  const RobotModel r = RobotModel::from_urdf_file(dir / "r.urdf");
  const auto p = r.collision_primitives({})[0];
  EXPECT_EQ(p.type, PrimitiveType::kBox);
  Eigen::Vector3d e = p.extents;
  std::sort(e.data(), e.data() + 3);
  EXPECT_NEAR(e[0], 0.1, 1e-9);
  EXPECT_NEAR(e[1], 0.2, 1e-9);
  EXPECT_NEAR(e[2], 0.4, 1e-9);
  EXPECT_TRUE(p.contains({1.2, 0.1, 0.05}));
  EXPECT_INVALID(
      RobotModel::from_urdf_string("<robot name=\"x\"><link name=\"a\"/><link", "bad.urdf"),
      "bad.urdf: malformed XML");
  EXPECT_INVALID(RobotModel::from_urdf_string(
                     "<robot name=\"x\"><joint name=\"j\" type=\"revolute\"/></robot>", "bad.urdf"),
                 "not a valid URDF");
  EXPECT_INVALID(
      RobotModel::from_urdf_string(
          R"(<robot name="x"><link name="a"><collision><geometry><mesh filename="package://p/m.stl"/></geometry></collision></link></robot>)",
          "p.urdf"),
      "package://");
  std::ofstream(dir / "j.json") << R"({"joints": {"la_j1": 0.5}, "default_position": 0.0})";
  const RobotModel bi =
      RobotModel::from_urdf_file(HEMLINE_SOURCE_DIR + std::string("/data/robot/bimanual.urdf"));
  const auto q = read_joint_positions(dir / "j.json", bi);
  EXPECT_EQ(q.size(), 44u);
  EXPECT_DOUBLE_EQ(q.at("la_j1"), 0.5);
  std::ofstream(dir / "k.json") << R"({"positions": {}})";
  EXPECT_INVALID(read_joint_positions(dir / "k.json", bi), "unknown key 'positions'");
  std::filesystem::remove_all(dir);
}

TEST(RobotModel, NothingOfTheUrdfIsDroppedSilently) {
  // urdfdom drops a collision geometry it cannot read and, behind a kinematic loop, a whole
  // subtree — saying so only on stderr. The model refuses such files, naming what is lost.
  std::ifstream in(std::string(HEMLINE_SOURCE_DIR) + "/data/robot/bimanual.urdf");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string urdf = ss.str();
  auto with = [&](const std::string& from, const std::string& to) {
    std::string s = urdf;
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  EXPECT_INVALID(
      RobotModel::from_urdf_string(with("<parent link=\"base\"/><child link=\"la_base\"/>",
                                        "<parent link=\"la_link5\"/><child link=\"la_base\"/>"),
                                   "loop.urdf"),
      "loop.urdf: 26 of its 53 links are not connected to the root 'base'");
  EXPECT_INVALID(
      RobotModel::from_urdf_string(
          with("<box size=\"0.16 0.16 0.03\"/>", "<box size=\"nan 0.16 0.03\"/>"), "nan.urdf"),
      "link 'la_base' declares 2 collision geometries but 1 could be read");
  EXPECT_INVALID(
      RobotModel::from_urdf_string(with("<origin xyz=\"0 0 0.015\" rpy=\"0 0 0\"/><geometry><box",
                                        "<origin xyz=\"0 0 inf\" rpy=\"0 0 0\"/><geometry><box"),
                                   "inf.urdf"),
      "inf.urdf: link 'la_base'");
  EXPECT_NO_THROW(RobotModel::from_urdf_string(urdf, "bimanual.urdf"));
}

}  // namespace hemline::robot
