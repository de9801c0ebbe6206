#include "hemline/robot/robot.hpp"

#include <cmath>

#include "hemline/core/error.hpp"

namespace hemline::robot {

const char* to_string(Hand h) {
  return h == Hand::Left ? "left" : "right";
}

Hand parse_hand(const std::string& name) {
  if (name == "left") return Hand::Left;
  if (name == "right") return Hand::Right;
  fail("hand '", name, "' is unknown; allowed: left, right");
}

const char* to_string(HandPosture p) {
  switch (p) {
    case HandPosture::PreGrasp:
      return "pre_grasp";
    case HandPosture::Grasp:
      return "grasp";
    case HandPosture::PostGrasp:
      return "post_grasp";
  }
  return "?";
}

HandPosture parse_posture(const std::string& name) {
  if (name == "pre_grasp") return HandPosture::PreGrasp;
  if (name == "grasp") return HandPosture::Grasp;
  if (name == "post_grasp") return HandPosture::PostGrasp;
  fail("hand posture '", name, "' is unknown; allowed: pre_grasp, grasp, post_grasp");
}

Eigen::Isometry3d grasp_pose(const Eigen::Vector3d& position, const Eigen::Vector3d& approach,
                             const Eigen::Vector3d& orientation) {
  require(position.allFinite() && approach.allFinite() && orientation.allFinite(),
          "grasp_pose: position, approach and orientation must be finite");
  require(approach.norm() > 1e-12, "grasp_pose: the approach vector is zero");
  const Eigen::Vector3d a = approach.normalized();
  const Eigen::Vector3d o_perp = orientation - orientation.dot(a) * a;
  require(o_perp.norm() > 1e-6 * std::max(1.0, orientation.norm()),
          "grasp_pose: the orientation vector is zero or parallel to the approach vector");
  const Eigen::Vector3d o = o_perp.normalized();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = o;
  X.linear().col(1) = a.cross(o);
  X.linear().col(2) = a;
  X.translation() = position;
  return X;
}

}  // namespace hemline::robot
