#include "hemline/sim/cell.hpp"

#include <cmath>

#include "hemline/core/error.hpp"

namespace hemline::sim {

CellRobot::CellRobot(Workcell& cell) : cell_(cell) {
  cell_.robot();  // throws if the scene has no robot
}

robot::MotionResult CellRobot::move_hand(robot::Hand hand, const Eigen::Isometry3d& X,
                                         double duration_s) {
  return cell_.robot().move_hand(hand, X, duration_s);
}
robot::MotionResult CellRobot::move_hand_free(robot::Hand hand, const Eigen::Isometry3d& X,
                                              double duration_s) {
  return cell_.robot().move_hand_free(hand, X, duration_s);
}
bool CellRobot::hand_moving(robot::Hand hand) const {
  return cell_.robot().hand_moving(hand);
}
std::string CellRobot::motion_error(robot::Hand hand) const {
  return cell_.robot().motion_error(hand);
}
void CellRobot::set_posture(robot::Hand hand, robot::HandPosture posture) {
  cell_.robot().set_posture(hand, posture);
}
robot::HandPosture CellRobot::posture(robot::Hand hand) const {
  return cell_.robot().posture(hand);
}
Eigen::Isometry3d CellRobot::hand_pose(robot::Hand hand) const {
  return cell_.robot().hand_pose(hand);
}
robot::JointState CellRobot::joint_state() const {
  return cell_.robot().joint_state();
}
Eigen::Isometry3d CellRobot::base_pose() const {
  return cell_.robot().base();
}
bool CellRobot::reachable(robot::Hand hand, const Eigen::Isometry3d& X) const {
  return cell_.robot().reachable(hand, X);
}
std::vector<robot::Primitive> CellRobot::collision_primitives() const {
  return cell_.robot().collision_primitives();
}
bool CellRobot::holding(robot::Hand hand) const {
  for (const Workcell::HeldGrasp& g : cell_.grasps(hand))
    if (cell_.garments()[static_cast<std::size_t>(g.garment)].cloth->grasp_status(g.grasp).active)
      return true;
  return false;
}
void CellRobot::wait(double seconds) {
  require(std::isfinite(seconds) && seconds > 0, "CellRobot::wait: seconds = ", seconds,
          " must be finite and > 0");
  cell_.step(seconds);
}
double CellRobot::wait_motions(double max_s) {
  return cell_.settle_motions(max_s);
}

CellCamera::CellCamera(const Workcell& cell) : cell_(cell) {}

const Camera& CellCamera::camera() const {
  return cell_.kinect().camera();
}

Frame CellCamera::capture(std::uint64_t noise_seed) {
  cell_.capture(noise_seed, last_);
  return last_.frame;
}

}  // namespace hemline::sim
