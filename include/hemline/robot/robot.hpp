// The robot interface every task talks to (thesis 1.2: two 7-DOF arms, five-fingered hands, a
// depth camera): the simulated workcell implements it (sim::CellRobot), and so does a driver for a
// real robot. A task that drives only this interface and a DepthSensor (sensor.hpp) runs
// unchanged on either.
//
// Hands are addressed by side; a hand pose is its tool frame (between thumb and forefinger tips)
// in the world: z = approach vector a (along the fingers), x = orientation vector o (towards the
// thumb), y = a × o = −n (thesis 4.3.1: n = o × a points out of the palm). World frame: z up.
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

#include "hemline/robot/primitive.hpp"

namespace hemline::robot {

/// The robot's two hands. In the head-centric frame of thesis 6.2.2, Right takes the + of eq. 6.5
/// (the head's +u side) and Left the −.
enum class Hand { Left, Right };
const char* to_string(Hand h);
/// "left" / "right". @throws InvalidArgument otherwise.
Hand parse_hand(const std::string& name);
/// The other hand.
inline Hand other(Hand h) {
  return h == Hand::Left ? Hand::Right : Hand::Left;
}

/// The three hand configurations of a grasp (thesis 4.3.1): pre-grasp (open: room between the
/// thumb and the fore- and middle fingers), grasp (closed on the fabric), post-grasp (holding,
/// ring and little fingers stretched out to push the hanging garment's opening to the camera).
enum class HandPosture { PreGrasp, Grasp, PostGrasp };
const char* to_string(HandPosture p);
/// "pre_grasp", "grasp", "post_grasp". @throws InvalidArgument otherwise.
HandPosture parse_posture(const std::string& name);
/// Grasp and post-grasp hold; pre-grasp is open.
inline bool holds(HandPosture p) {
  return p != HandPosture::PreGrasp;
}

/// Joint positions by joint name (radians, metres for prismatic joints): the one joint map of
/// hemline (URDF joint names).
using JointState = std::map<std::string, double>;

struct MotionResult {
  bool accepted = false;  ///< false: the robot does not move (message says why)
  std::string message;
};

class Robot {
 public:
  virtual ~Robot() = default;
  /// Starts moving the hand's tool frame to X_world_hand on a straight line (position linear,
  /// orientation slerped, smooth in time) taking `duration_s`. Returns at once; the motion
  /// completes while the robot runs (wait_motions). An unreachable goal is refused and the arm
  /// stays put.
  virtual MotionResult move_hand(Hand hand, const Eigen::Isometry3d& X_world_hand,
                                 double duration_s) = 0;
  /// A free-space move of the hand to X_world_hand: the arm's joints interpolated (smooth in
  /// time) from where they are to an inverse-kinematics solution of the goal, so the tool frame
  /// does not follow a straight line — for approaches through free space where a straight line
  /// would cross a joint limit. Refused, the arm staying put, for an unreachable goal.
  virtual MotionResult move_hand_free(Hand hand, const Eigen::Isometry3d& X_world_hand,
                                      double duration_s) = 0;
  virtual bool hand_moving(Hand hand) const = 0;
  /// Why the last motion of `hand` stopped early (empty if it did not).
  virtual std::string motion_error(Hand hand) const = 0;
  virtual void set_posture(Hand hand, HandPosture posture) = 0;
  virtual HandPosture posture(Hand hand) const = 0;
  virtual Eigen::Isometry3d hand_pose(Hand hand) const = 0;
  virtual JointState joint_state() const = 0;
  /// The robot's base (root link) in the world.
  virtual Eigen::Isometry3d base_pose() const = 0;
  /// Whether the arm can put the hand at X_world_hand from where it is now (inverse kinematics
  /// within the joint limits, the test move_hand makes before it accepts a goal); nothing moves.
  virtual bool reachable(Hand hand, const Eigen::Isometry3d& X_world_hand) const = 0;
  /// The collision primitives of every link at the current joint state, in the world (the
  /// semantic self-filter's input, thesis 4.1.2).
  virtual std::vector<Primitive> collision_primitives() const = 0;
  /// Whether the hand's closed fingers hold something (a real hand senses it from its finger
  /// joints or forces); false for an open hand.
  virtual bool holding(Hand hand) const = 0;
  /// Lets `seconds` (> 0) pass with the robot running: a real robot waits, a simulated one steps
  /// its world. @throws InvalidArgument if seconds is not finite and > 0.
  virtual void wait(double seconds) = 0;
  /// Waits until no hand moves, at most `max_s`; returns the time waited.
  virtual double wait_motions(double max_s) = 0;
};

/// A hand pose from a grasp position, approach vector a and orientation vector o (thesis 4.3.1):
/// o is made orthogonal to a. @throws InvalidArgument if a or o is zero or they are parallel.
Eigen::Isometry3d grasp_pose(const Eigen::Vector3d& position, const Eigen::Vector3d& approach,
                             const Eigen::Vector3d& orientation);

}  // namespace hemline::robot
