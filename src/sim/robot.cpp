#include "hemline/sim/robot.hpp"

#include <cmath>
#include <utility>

#include "hemline/core/error.hpp"

namespace hemline::sim {
namespace {

int side(robot::Hand h) {
  return h == robot::Hand::Left ? 0 : 1;
}
const char* prefix(robot::Hand h) {
  return h == robot::Hand::Left ? "l" : "r";
}
constexpr const char* kFingers[5] = {"th", "ff", "mf", "rf", "lf"};

Eigen::Isometry3d interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = (1 - s) * a.translation() + s * b.translation();
  X.linear() = Eigen::Quaterniond(a.linear())
                   .slerp(s, Eigen::Quaterniond(b.linear()))
                   .normalized()
                   .toRotationMatrix();
  return X;
}

}  // namespace

SimRobot::SimRobot(robot::RobotModel model, const Eigen::Isometry3d& X_world_base,
                   const robot::JointState& start)
    : model_(std::move(model)), base_(X_world_base) {
  require(base_.matrix().allFinite(), "SimRobot: base pose is not finite");
  for (robot::Hand h : {robot::Hand::Left, robot::Hand::Right})
    model_.chain_joints(tool_link(h));  // checks links
  q_ = model_.zero_positions();
  for (const auto& [name, value] : start) q_[name] = value;
  model_.link_poses(q_, base_);  // checks names and limits
  for (robot::Hand h : {robot::Hand::Left, robot::Hand::Right}) apply_posture(h);
}

SimRobot SimRobot::from_urdf_file(const std::filesystem::path& urdf,
                                  const Eigen::Isometry3d& X_world_base,
                                  const robot::JointState& start) {
  return SimRobot(robot::RobotModel::from_urdf_file(urdf), X_world_base, start);
}

std::string SimRobot::tool_link(robot::Hand hand) const {
  return std::string(prefix(hand)) + "h_tool";
}

void SimRobot::apply_posture(robot::Hand hand) {
  const auto& f = posture_[side(hand)] == robot::HandPosture::PreGrasp ? postures_.pre_grasp
                  : posture_[side(hand)] == robot::HandPosture::Grasp  ? postures_.grasp
                                                                       : postures_.post_grasp;
  for (const auto& j : model_.joints()) {
    for (int k = 0; k < 5; ++k) {
      const std::string p = std::string(prefix(hand)) + "h_" + kFingers[k] + "_";
      if (j.name.rfind(p, 0) == 0) q_[j.name] = j.lower + f[k] * (j.upper - j.lower);
    }
  }
}

robot::MotionResult SimRobot::start_motion(robot::Hand hand, const Eigen::Isometry3d& X,
                                           double duration_s, bool joint_space, const char* who) {
  require(std::isfinite(duration_s) && duration_s > 0, who, ": duration ", duration_s,
          " s must be > 0");
  require(X.matrix().allFinite(), who, ": the ", to_string(hand),
          " hand's target pose is not finite");
  const robot::IkResult r = model_.solve_ik(tool_link(hand), X, q_, {}, base_);
  if (!r.reached) return {false, r.message};
  Motion m{true, joint_space, hand_pose(hand), X, {}, {}, duration_s, 0.0, ""};
  if (joint_space) {
    m.q_from = q_;
    m.q_to = r.q;
  }
  motion_[side(hand)] = std::move(m);
  return {true, ""};
}

robot::MotionResult SimRobot::move_hand(robot::Hand hand, const Eigen::Isometry3d& X,
                                        double duration_s) {
  return start_motion(hand, X, duration_s, false, "move_hand");
}

robot::MotionResult SimRobot::move_hand_free(robot::Hand hand, const Eigen::Isometry3d& X,
                                             double duration_s) {
  return start_motion(hand, X, duration_s, true, "move_hand_free");
}

bool SimRobot::hand_moving(robot::Hand hand) const {
  return motion_[side(hand)].active;
}
std::string SimRobot::motion_error(robot::Hand hand) const {
  return motion_[side(hand)].error;
}

void SimRobot::set_posture(robot::Hand hand, robot::HandPosture posture) {
  posture_[side(hand)] = posture;
  apply_posture(hand);
}

robot::HandPosture SimRobot::posture(robot::Hand hand) const {
  return posture_[side(hand)];
}

Eigen::Isometry3d SimRobot::hand_pose(robot::Hand hand) const {
  return model_.link_pose(q_, tool_link(hand), base_);
}

void SimRobot::advance(double dt) {
  require(std::isfinite(dt) && dt > 0, "SimRobot::advance: dt ", dt, " must be > 0");
  robot::IkOptions local;
  local.restarts = 0;  // follow the path continuously from the current joint positions
  local.max_iterations = 60;
  for (robot::Hand h : {robot::Hand::Left, robot::Hand::Right}) {
    Motion& m = motion_[side(h)];
    if (!m.active) continue;
    m.elapsed = std::min(m.duration, m.elapsed + dt);
    const double s = m.elapsed / m.duration, smooth = s * s * (3 - 2 * s);
    if (m.joint_space) {
      // Only this arm's joints differ between q_from and q_to (the IK changed its chain).
      for (const auto& [name, to] : m.q_to) {
        const double from = m.q_from.at(name);
        if (to != from) q_[name] = from + smooth * (to - from);
      }
      if (m.elapsed >= m.duration) m.active = false;
      continue;
    }
    const robot::IkResult r =
        model_.solve_ik(tool_link(h), interpolate(m.from, m.to, smooth), q_, local, base_);
    if (!r.reached) {
      m.active = false;
      m.error = r.message;
      continue;
    }
    q_ = r.q;
    if (m.elapsed >= m.duration) m.active = false;
  }
}

void SimRobot::set_joint_state(const robot::JointState& q) {
  robot::JointState next = q_;
  for (const auto& [name, value] : q) next[name] = value;
  model_.link_poses(next, base_);  // checks names and limits
  q_ = next;
}

bool SimRobot::reachable(robot::Hand hand, const Eigen::Isometry3d& X) const {
  require(X.matrix().allFinite(), "SimRobot::reachable: the ", to_string(hand),
          " hand's pose is not finite");
  return model_.solve_ik(tool_link(hand), X, q_, {}, base_).reached;
}

robot::IkResult SimRobot::place_hand(robot::Hand hand, const Eigen::Isometry3d& X) {
  const robot::IkResult r = model_.solve_ik(tool_link(hand), X, q_, {}, base_);
  if (r.reached) {
    q_ = r.q;
    motion_[side(hand)] = Motion{};
  }
  return r;
}

std::vector<robot::Primitive> SimRobot::collision_primitives() const {
  return model_.collision_primitives(q_, base_);
}

}  // namespace hemline::sim
