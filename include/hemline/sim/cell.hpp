// The workcell behind the robot interfaces: CellRobot is the robot::Robot and CellCamera the
// robot::DepthSensor of a Workcell, so that a task drives the simulated robot exactly as it would
// drive a real one (task/ never sees SimRobot, Cloth or the Kinect's ground truth through them).
//
// CellRobot::holding(h) is the simulated hand's grasp sensor: some cloth is caught between its
// fingers (an active grasp of a garment). wait(s) steps the workcell s seconds; wait_motions
// steps it until no hand moves (Workcell::settle_motions). CellCamera captures the workcell's
// virtual Kinect with the given noise seed and keeps the last capture's ground truth for scoring
// (last_truth), which a task's perception never reads.
#pragma once

#include <cstdint>

#include "hemline/robot/robot.hpp"
#include "hemline/robot/sensor.hpp"
#include "hemline/sim/workcell.hpp"

namespace hemline::sim {

class CellRobot final : public robot::Robot {
 public:
  /// @throws InvalidArgument if the workcell's scene has no robot.
  explicit CellRobot(Workcell& cell);
  robot::MotionResult move_hand(robot::Hand hand, const Eigen::Isometry3d& X_world_hand,
                                double duration_s) override;
  robot::MotionResult move_hand_free(robot::Hand hand, const Eigen::Isometry3d& X_world_hand,
                                     double duration_s) override;
  bool hand_moving(robot::Hand hand) const override;
  std::string motion_error(robot::Hand hand) const override;
  void set_posture(robot::Hand hand, robot::HandPosture posture) override;
  robot::HandPosture posture(robot::Hand hand) const override;
  Eigen::Isometry3d hand_pose(robot::Hand hand) const override;
  robot::JointState joint_state() const override;
  Eigen::Isometry3d base_pose() const override;
  bool reachable(robot::Hand hand, const Eigen::Isometry3d& X_world_hand) const override;
  std::vector<robot::Primitive> collision_primitives() const override;
  bool holding(robot::Hand hand) const override;
  void wait(double seconds) override;
  double wait_motions(double max_s) override;

 private:
  Workcell& cell_;
};

class CellCamera final : public robot::DepthSensor {
 public:
  explicit CellCamera(const Workcell& cell);
  const Camera& camera() const override;
  Frame capture(std::uint64_t noise_seed) override;
  /// The ground truth of the last capture (object and element ids, true depth); empty before
  /// the first capture. For scoring only.
  const RenderResult& last_truth() const { return last_.truth; }

 private:
  const Workcell& cell_;
  KinectCapture last_;
};

}  // namespace hemline::sim
