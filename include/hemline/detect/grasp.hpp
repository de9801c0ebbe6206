// The grasps around an interactive detection (thesis 4.3.1, 4.3.3):
//
//   initial_grasp   picks a garment lying on the table up so that its opening shows: 2-D PCA of
//                   its points (vertical coordinate omitted), the line r = μ + ½√λ₁ v₁ + t v₂ of
//                   eq. 4.15, the highest point within 1 cm of it as grasp position Q, approach
//                   straight down, orientation o = −v₁, the hand by the side o points to, the
//                   pre-grasp 5 cm above Q. The thesis leaves the sign of v₁ (towards the opening
//                   or the closed end) to the user; here it is resolved from the width profile
//                   (OpeningEnd) and reported.
//   post_grasp_pose turns the holding hand about the vertical so that v₁ (the opening's side)
//                   faces a given direction (e.g. the camera), at a given position.
//   BoundaryGraspPlanner  the boundary grasp: over consecutive frames, the segment p_n … p_{n+l}
//                   of length L ≈ 5 cm minimising E = α₁E_curv + α₂E_dist + α₃E_orient
//                   (eqs. 4.16–4.19); pre-grasp at the segment's middle, grasp 7 cm along the
//                   approach vector a = normal of a RANSAC plane through the boundary points,
//                   tilted at most 20° out of the table plane; o from the end points projected
//                   onto the plane.
//
// Frames: world, `up` = the table normal (z by default). Robot sides: `left` is the robot's left
// (+y in the workcell, whose robot stands at −x facing +x).
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hemline/robot/robot.hpp"
#include "hemline/vision/plane.hpp"

namespace hemline::detect {

/// How the direction of v₁ is chosen.
enum class OpeningEnd {
  AsComputed,  ///< the eigenvector as the PCA returns it (the thesis: the user decides)
  Wider,       ///< towards the wider end (knit caps, whose crown tapers; tubes' open ends)
  Narrower     ///< towards the narrower end
};
const char* to_string(OpeningEnd e);
/// "as_computed", "wider", "narrower". @throws InvalidArgument otherwise.
OpeningEnd parse_opening_end(const std::string& name);

struct InitialGraspOptions {
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();    ///< table normal
  Eigen::Vector3d left = Eigen::Vector3d::UnitY();  ///< the robot's left (orthogonal to up)
  double line_distance_m = 0.01;                    ///< points this close to the line r
  /// The line's offset along v₁ in units of √λ₁: ½ is eq. 4.15 (the knit cap's front area);
  /// larger moves the grasp towards the opening (e.g. for longer garments).
  double line_offset = 0.5;
  double pre_grasp_m = 0.05;  ///< d_pre
  /// Q is lowered by this below the highest point (a hand closing on fabric, not above it).
  double grasp_depth_m = 0.0;
  OpeningEnd opening_end = OpeningEnd::Wider;
  double end_fraction = 0.25;  ///< share of the v₁ extent at each end whose width is compared
  void validate(const std::string& who) const;
};

struct InitialGrasp {
  bool found = false;
  std::string message;                             ///< why not found
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();  ///< μ (in the table plane, at mean height)
  Eigen::Vector3d v1 = Eigen::Vector3d::Zero(), v2 = Eigen::Vector3d::Zero();  ///< in-plane
  double lambda1 = 0, lambda2 = 0;
  bool flipped = false;  ///< v₁ was reversed from the PCA's sign by the opening-end rule
  double width_v1_end = 0, width_other_end = 0;  ///< widths (m) of the two ends (after flip)
  robot::Hand hand = robot::Hand::Left;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< Q
  Eigen::Vector3d approach = Eigen::Vector3d::Zero(), orientation = Eigen::Vector3d::Zero();
  Eigen::Isometry3d pre_grasp = Eigen::Isometry3d::Identity(),
                    grasp = Eigen::Isometry3d::Identity();
  int line_points = 0;  ///< points within line_distance_m of r
};

/// The initial grasp of the garment whose points (world) are given, e.g. the filter's garment
/// segment. found = false (with a message) if no point lies within line_distance_m of r.
/// @throws InvalidArgument for fewer than 10 points, non-finite points (naming the index), bad
///   options.
InitialGrasp initial_grasp(const std::vector<Eigen::Vector3d>& points,
                           const InitialGraspOptions& options = {});

/// The post-grasp pose: `grasp` (the hand's grasp pose) turned about `up` so that the in-plane
/// opening direction v₁ points along `face` projected into the table plane, moved to `position`.
/// @throws InvalidArgument if v₁ or face lies along up, or inputs are not finite.
Eigen::Isometry3d post_grasp_pose(const InitialGrasp& grasp, const Eigen::Vector3d& position,
                                  const Eigen::Vector3d& face,
                                  const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

struct BoundaryGraspOptions {
  double segment_length_m = 0.05;  ///< L
  double alpha_curv = 1.0, alpha_dist = 1.0, alpha_orient = 1.0;
  double grasp_distance_m = 0.07;     ///< d_grasp
  double max_approach_tilt_deg = 20;  ///< a deviates at most this from the table plane
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double plane_inlier_m = 0.01;  ///< RANSAC inlier distance of the boundary plane
  int plane_iterations = 200;
  std::uint32_t seed = 0;
  void validate(const std::string& who) const;
};

struct BoundarySegment {
  int first = -1, last = -1;  ///< indices n and n + l (mod N) of the clockwise boundary
  double length_m = 0, E = 0, E_curv = 0, E_dist = 0, E_orient = 0;
};

struct BoundaryGrasp {
  bool found = false;
  std::string message;
  robot::Hand hand = robot::Hand::Left;
  /// The boundary as used: clockwise seen from the robot point, closed implicitly.
  std::vector<Eigen::Vector3d> boundary;
  BoundarySegment segment;
  vision::Plane plane;            ///< RANSAC plane of the boundary points
  bool approach_limited = false;  ///< the plane normal was tilted towards the table plane
  Eigen::Vector3d pre_grasp_position = Eigen::Vector3d::Zero(), position = Eigen::Vector3d::Zero();
  Eigen::Vector3d approach = Eigen::Vector3d::Zero(), orientation = Eigen::Vector3d::Zero();
  Eigen::Isometry3d pre_grasp = Eigen::Isometry3d::Identity(),
                    grasp = Eigen::Isometry3d::Identity();
  int frames = 0;  ///< frames seen so far
  /// Segments with a lower E that the feasibility test (e.g. the arm's reach) rejected.
  int rejected = 0;
};

/// The boundary grasp over consecutive frames (eq. 4.18 compares the segment's end points with
/// those chosen in the previous frame; the first frame has E_dist = 0).
///
/// "Clockwise" (thesis 4.3.3) is taken as seen from the robot: then the minimum of E_orient
/// (eq. 4.19) lies on the robot's left side of the boundary for the left hand, and on its right
/// side for the right hand — the reachability the term is for (seen from a camera facing the
/// robot, as in the workcell, that order is counter-clockwise). The approach vector is the
/// plane normal pointing away from the camera (the opening faces the camera; the thumb goes in).
class BoundaryGraspPlanner {
 public:
  /// `robot_point`: where the robot looks from (e.g. between its shoulders); `camera_point`:
  /// the camera's position. @throws InvalidArgument for bad options or non-finite points.
  BoundaryGraspPlanner(robot::Hand hand, const Eigen::Vector3d& robot_point,
                       const Eigen::Vector3d& camera_point,
                       const BoundaryGraspOptions& options = {});
  /// One frame's boundary (world, either orientation; made clockwise as seen from the robot
  /// point). found = false if the boundary is shorter than L or no plane fits. Returns the
  /// grasp for this frame (the latest is the one to execute). `feasible` (optional), e.g. "the
  /// arm reaches the pre-grasp and grasp poses": the segment is the lowest-E one whose grasp it
  /// accepts (`rejected` counts those passed over; none accepted: found = false).
  /// @throws InvalidArgument for fewer than 3 or non-finite points.
  BoundaryGrasp update(const std::vector<Eigen::Vector3d>& boundary,
                       const std::function<bool(const BoundaryGrasp&)>& feasible = {});
  void reset() {
    previous_.reset();
    frames_ = 0;
  }

 private:
  robot::Hand hand_;
  Eigen::Vector3d robot_, camera_;
  BoundaryGraspOptions options_;
  std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> previous_;
  int frames_ = 0;
};

/// The grasps as JSON objects (for the CLI and the task's records).
std::string to_json(const InitialGrasp& g);
std::string to_json(const BoundaryGrasp& g);

}  // namespace hemline::detect
