// The robot interface every task talks to: a simulated robot (sim::SimRobot) implements it, and
// so could a driver for a real two-armed robot with hands (thesis 1.2: two 7-DOF arms, five-
// fingered hands). Hands are addressed by side; a hand pose is its tool frame (between thumb and
// forefinger tips) in the world: z = approach vector a (along the fingers), x = orientation
// vector o (towards the thumb), y = a × o = −n (thesis 4.3.1: n = o × a points out of the palm).
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <string>

namespace hemline {

enum class Hand { Left, Right };
const char* to_string(Hand h);
/// "left" / "right". @throws InvalidArgument otherwise.
Hand parse_hand(const std::string& name);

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

/// Joint positions by joint name (radians, metres for prismatic joints).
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
  /// completes while the robot runs. An unreachable goal is refused and the arm stays put.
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
};

/// A hand pose from a grasp position, approach vector a and orientation vector o (thesis 4.3.1):
/// o is made orthogonal to a. @throws InvalidArgument if a or o is zero or they are parallel.
Eigen::Isometry3d grasp_pose(const Eigen::Vector3d& position, const Eigen::Vector3d& approach,
                             const Eigen::Vector3d& orientation);

}  // namespace hemline
