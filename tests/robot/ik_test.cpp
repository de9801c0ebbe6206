#include <gtest/gtest.h>

#include <random>

#include "hemline/core/error.hpp"
#include "hemline/robot/model.hpp"

using namespace hemline;
using namespace hemline::robot;

namespace {

const RobotModel& bimanual() {
  static const RobotModel m =
      RobotModel::from_urdf_file(std::string(HEMLINE_SOURCE_DIR) + "/data/robot/bimanual.urdf");
  return m;
}

double angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a * b.transpose()).angle();
}

}  // namespace

TEST(InverseKinematics, ChainsOfTheBimanualRobot) {
  const auto left = bimanual().chain_joints("lh_tool");
  ASSERT_EQ(left.size(), 7U);
  EXPECT_EQ(left.front(), "la_j1");
  EXPECT_EQ(left.back(), "la_j7");
  EXPECT_EQ(bimanual().chain_joints("rh_tool").front(), "ra_j1");
  EXPECT_THROW(bimanual().chain_joints("nose"), InvalidArgument);
}

// The acceptance: ≥ 95 % of random reachable hand poses (forward kinematics of random
// joint positions within the limits) are reached within 1 mm / 1°, from the zero posture, and
// every solution respects the limits.
TEST(InverseKinematics, ReachesRandomReachablePoses) {
  const RobotModel& m = bimanual();
  std::mt19937_64 rng(42);
  const Eigen::Isometry3d base(Eigen::Translation3d(-0.4, 0, -0.3));
  int reached = 0, total = 0;
  for (const char* tip : {"lh_tool", "rh_tool"}) {
    for (int trial = 0; trial < 100; ++trial) {
      JointState q = m.zero_positions();
      for (const auto& j : m.joints())
        q[j.name] = std::uniform_real_distribution<double>(j.lower, j.upper)(rng);
      const Eigen::Isometry3d target = m.link_pose(q, tip, base);
      const IkResult r = m.solve_ik(tip, target, m.zero_positions(), {}, base);
      const Eigen::Isometry3d got = m.link_pose(r.q, tip, base);  // throws if outside limits
      const double dp = (got.translation() - target.translation()).norm();
      const double da = angle_between(got.linear(), target.linear());
      ++total;
      if (dp < 1e-3 && da < M_PI / 180) ++reached;
      EXPECT_EQ(r.reached, dp < 2.1e-4 && da < 2.1e-3) << tip << " " << trial;
      if (!r.reached) {
        EXPECT_FALSE(r.message.empty());
      }
      // Only the chain's joints move.
      for (const auto& [name, value] : r.q)
        if (name.rfind(tip[0] == 'l' ? "la_" : "ra_", 0) != 0) {
          EXPECT_EQ(value, m.zero_positions().at(name)) << name;
        }
    }
  }
  std::printf("IK: %d of %d random reachable poses within 1 mm / 1 deg\n", reached, total);
  EXPECT_GE(reached, 0.95 * total);
}

TEST(InverseKinematics, UnreachableIsAResultNotAnError) {
  const RobotModel& m = bimanual();
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(3, 0, 0);
  IkOptions o;
  o.restarts = 2;
  const IkResult r = m.solve_ik("lh_tool", far, m.zero_positions(), o);
  EXPECT_FALSE(r.reached);
  EXPECT_GT(r.position_error, 1.0);
  EXPECT_NE(r.message.find("cannot reach"), std::string::npos) << r.message;
  Eigen::Isometry3d bad = far;
  bad.translation().x() = NAN;
  EXPECT_THROW(m.solve_ik("lh_tool", bad, m.zero_positions()), InvalidArgument);
  bad = far;
  bad.linear() *= 2;
  EXPECT_THROW(m.solve_ik("lh_tool", bad, m.zero_positions()), InvalidArgument);
  EXPECT_THROW(m.solve_ik("nose", far, m.zero_positions()), InvalidArgument);
  o.max_iterations = 0;
  EXPECT_THROW(m.solve_ik("lh_tool", far, m.zero_positions(), o), InvalidArgument);
  JointState partial{{"la_j1", 0.0}};
  EXPECT_THROW(m.solve_ik("lh_tool", far, partial), InvalidArgument);
}
