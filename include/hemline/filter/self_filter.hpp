// The robot self-filter as masks (thesis 4.1.2): which points of a cloud, and which pixels of an
// organized cloud, lie on the robot — inside one of its collision primitives (robot::Robot::
// collision_primitives(), the URDF's links posed at the current joint state) grown by a padding
// that covers the calibration error and the depth camera's noise at the robot's surface.
//
// Both masks use one inside test (robot::Primitive::contains with the padding), each primitive
// culled first by its padded world bounds; the results equal the plain test of every primitive.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "hemline/core/cloud.hpp"
#include "hemline/core/image.hpp"
#include "hemline/robot/primitive.hpp"

namespace hemline::filter {

/// The robot's primitives prepared for many inside tests (padded world bounds once).
class RobotVolume {
 public:
  /// @throws InvalidArgument for a padding that is not finite and >= 0, or an invalid primitive.
  RobotVolume(std::span<const robot::Primitive> primitives, double padding_m);
  /// Is the world point inside some primitive (padded)? False for non-finite points.
  bool contains(const Eigen::Vector3d& p_world) const;
  double padding_m() const { return padding_; }

 private:
  std::vector<robot::Primitive> primitives_;
  std::vector<Eigen::AlignedBox3d> bounds_;
  double padding_;
};

/// Per point: on the robot (1) or not (0).
std::vector<std::uint8_t> robot_points(std::span<const Eigen::Vector3d> points_world,
                                       const RobotVolume& robot);

struct RobotPixelOptions {
  /// Only the pixels in this box are tested (e.g. the detector's region of interest); whole image
  /// when empty.
  std::optional<PixelBox> region;
  /// Every pixel on the robot is grown into a (2 g + 1)² square (within the image): the robot's
  /// silhouette plus the mixed pixels along it. 0 = the pixels alone.
  int grow_px = 0;
};

/// The pixels of an organized cloud (points in the world frame) whose point lies on the robot:
/// 1 on the robot, 0 elsewhere, the cloud's width × height.
/// @throws InvalidArgument for an unorganized cloud, a region outside the image, grow_px < 0.
BinaryImage robot_pixels(const OrganizedCloud& cloud, const RobotVolume& robot,
                         const RobotPixelOptions& options = {});

}  // namespace hemline::filter
