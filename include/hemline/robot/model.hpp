// The robot's kinematic model from its URDF (urdfdom + orocos-kdl): forward kinematics (link
// poses), one collision primitive per collision geometry of every link (box, cylinder, sphere,
// capsule; a mesh by its oriented bounding box) — what the semantic self-filter (thesis 4.1.2) and
// the workcell's robot use — and inverse kinematics within the joint limits.
//
// Primitive descriptions are the collision elements' names, or "<link>_c<k>" for unnamed ones.
// URDF has no capsule; hemline accepts <capsule radius= length=> (length of the cylindrical part,
// the convention of Gazebo/SDF) inside <geometry>. Mesh files (OBJ, PLY) are resolved relative to
// the URDF's directory ("file://" prefixes are stripped; "package://" is not resolvable and is an
// error) and scaled by the mesh's scale attribute.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hemline/robot/primitive.hpp"
#include "hemline/robot/robot.hpp"

namespace hemline::robot {

struct JointInfo {
  std::string name;
  double lower = 0, upper = 0;  ///< radians (or metres for prismatic joints)
};

/// Inverse kinematics settings (RobotModel::solve_ik).
struct IkOptions {
  double position_tolerance = 2e-4;  ///< m
  double angle_tolerance = 2e-3;     ///< rad
  int max_iterations = 200;          ///< per attempt
  int restarts = 10;                 ///< further attempts from random configurations
  std::uint64_t seed = 1;            ///< for the random restarts
  /// @throws InvalidArgument for non-positive tolerances or iterations, restarts < 0.
  void validate(const std::string& who) const;
};

struct IkResult {
  bool reached = false;       ///< both errors within tolerance
  JointState q;               ///< the seed with the chain's joints replaced (the best found)
  double position_error = 0;  ///< m
  double angle_error = 0;     ///< rad
  int iterations = 0;         ///< over all attempts
  std::string message;        ///< why it was not reached (empty when reached)
};

class RobotModel {
 public:
  /// @throws InvalidArgument if the URDF cannot be read or parsed, or a mesh cannot be loaded.
  static RobotModel from_urdf_file(const std::filesystem::path& path);
  /// `base_dir` resolves relative mesh paths.
  static RobotModel from_urdf_string(const std::string& xml, const std::string& source,
                                     const std::filesystem::path& base_dir = {});
  RobotModel(RobotModel&&) noexcept;
  RobotModel& operator=(RobotModel&&) noexcept;
  ~RobotModel();

  const std::string& name() const;
  const std::string& root_link() const;
  /// Movable (revolute, continuous, prismatic) joints in URDF order.
  const std::vector<JointInfo>& joints() const;
  std::size_t collision_count() const;

  /// Poses of all links in the world, X_world_root · FK(q).
  /// @throws InvalidArgument if `q` names a joint the URDF does not have (listing the allowed
  /// ones), lacks a movable joint (all must be given), or holds a value outside the joint's
  /// limits or a non-finite value.
  std::map<std::string, Eigen::Isometry3d> link_poses(
      const JointState& q,
      const Eigen::Isometry3d& X_world_root = Eigen::Isometry3d::Identity()) const;
  /// One primitive per collision geometry, posed in the world.
  std::vector<Primitive> collision_primitives(
      const JointState& q,
      const Eigen::Isometry3d& X_world_root = Eigen::Isometry3d::Identity()) const;
  /// All movable joints at 0 (clamped into their limits).
  JointState zero_positions() const;

  /// The movable joints on the path from the root to `link`, root first.
  /// @throws InvalidArgument for an unknown link (listing the links).
  std::vector<std::string> chain_joints(const std::string& link) const;
  /// One link's pose in the world (same checks as link_poses).
  Eigen::Isometry3d link_pose(
      const JointState& q, const std::string& link,
      const Eigen::Isometry3d& X_world_root = Eigen::Isometry3d::Identity()) const;
  /// Joint positions that put `link` at `X_world_link`, moving only the joints of its chain and
  /// staying within their limits: Levenberg–Marquardt damped least squares on the 6-D pose error
  /// (rotation weighted by 0.2 m/rad), joints projected onto their limits after every step, first
  /// from `seed`, then from `restarts` random configurations. Not reaching the pose is a result
  /// (reached = false, message says by how much), not an error.
  /// @throws InvalidArgument for an unknown link, a non-finite or non-rigid target, or an invalid
  ///   seed (as link_poses).
  IkResult solve_ik(const std::string& link, const Eigen::Isometry3d& X_world_link,
                    const JointState& seed, const IkOptions& options = {},
                    const Eigen::Isometry3d& X_world_root = Eigen::Isometry3d::Identity()) const;

 private:
  RobotModel();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads joint positions from JSON: {"joints": {"la_j1": 0.1, ...}} with an optional
/// "default_position": value applied to every joint of `model` not listed (without it, every
/// movable joint must be listed). @throws InvalidArgument for malformed JSON or unknown keys.
JointState read_joint_positions(const std::filesystem::path& path, const RobotModel& model);

}  // namespace hemline::robot
