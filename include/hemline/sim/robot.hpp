// The simulated robot's arms and hands (the kinematics; sim::CellRobot is the robot::Robot a task
// drives): the bimanual URDF (data/robot/bimanual.urdf, shared with the filter's
// self-filter) driven to commanded hand poses by inverse kinematics within the joint limits.
// Motions follow a straight line in Cartesian space (smoothstep in time), solved by IK every
// control step from the previous joint positions; a goal the arm cannot reach is refused before
// the arm moves, and a path the arm cannot follow stops where it could not go on (motion_error).
// Finger joints follow the hand posture (fractions of each finger joint's range, below).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <string>

#include "hemline/robot/model.hpp"
#include "hemline/robot/robot.hpp"

namespace hemline::sim {

/// Finger flexion per posture as a fraction of each joint's range (thumb, fore, middle, ring,
/// little finger).
struct PostureTable {
  std::array<double, 5> pre_grasp{0.15, 0.10, 0.10, 0.85, 0.85};
  std::array<double, 5> grasp{0.55, 0.50, 0.50, 0.85, 0.85};
  std::array<double, 5> post_grasp{0.55, 0.50, 0.50, 0.0, 0.0};
};

class SimRobot final {
 public:
  /// `urdf` with "<p>h_tool" links for p = l (left), r (right) and the finger joints
  /// "<p>h_{th,ff,mf,rf,lf}_j<k>". The arms start at the joint positions `start` (missing joints
  /// at 0 clamped into their limits). @throws InvalidArgument for a URDF without those links or
  /// invalid start positions.
  SimRobot(robot::RobotModel model, const Eigen::Isometry3d& X_world_base,
           const robot::JointState& start = {});
  static SimRobot from_urdf_file(const std::filesystem::path& urdf,
                                 const Eigen::Isometry3d& X_world_base,
                                 const robot::JointState& start = {});

  robot::MotionResult move_hand(robot::Hand hand, const Eigen::Isometry3d& X_world_hand,
                                double duration_s);
  robot::MotionResult move_hand_free(robot::Hand hand, const Eigen::Isometry3d& X_world_hand,
                                     double duration_s);
  bool hand_moving(robot::Hand hand) const;
  std::string motion_error(robot::Hand hand) const;
  void set_posture(robot::Hand hand, robot::HandPosture posture);
  robot::HandPosture posture(robot::Hand hand) const;
  Eigen::Isometry3d hand_pose(robot::Hand hand) const;
  robot::JointState joint_state() const { return q_; }

  /// Advances the motions by dt seconds. @throws InvalidArgument if dt ≤ 0 or not finite.
  void advance(double dt);
  /// Puts the arm at `q` at once (e.g. a home posture; limits checked).
  void set_joint_state(const robot::JointState& q);
  /// Moves the arm to a hand pose at once (IK with restarts). Returns the IK outcome; on failure
  /// the arm stays.
  robot::IkResult place_hand(robot::Hand hand, const Eigen::Isometry3d& X_world_hand);
  /// Whether inverse kinematics from the current joint state reaches the hand pose within the
  /// joint limits (the test move_hand() makes before it accepts a goal); nothing moves.
  bool reachable(robot::Hand hand, const Eigen::Isometry3d& X_world_hand) const;

  const robot::RobotModel& model() const { return model_; }
  const Eigen::Isometry3d& base() const { return base_; }
  std::string tool_link(robot::Hand hand) const;
  /// Collision primitives of all links at the current joint state (for rendering and the filter).
  std::vector<robot::Primitive> collision_primitives() const;
  PostureTable& postures() { return postures_; }

 private:
  struct Motion {
    bool active = false;
    bool joint_space = false;  ///< move_hand_free: q_from → q_to; else the straight line
    Eigen::Isometry3d from, to;
    robot::JointState q_from, q_to;
    double duration = 0, elapsed = 0;
    std::string error;
  };
  void apply_posture(robot::Hand hand);
  /// move_hand / move_hand_free: checks, the goal's IK, the motion record.
  robot::MotionResult start_motion(robot::Hand hand, const Eigen::Isometry3d& X, double duration_s,
                                   bool joint_space, const char* who);
  robot::RobotModel model_;
  Eigen::Isometry3d base_;
  robot::JointState q_;
  std::array<Motion, 2> motion_;
  std::array<robot::HandPosture, 2> posture_{robot::HandPosture::PreGrasp,
                                             robot::HandPosture::PreGrasp};
  PostureTable postures_;
};

}  // namespace hemline::sim
