// The depth camera a task looks through (thesis 4.1.1: a Kinect on the robot's head): the
// simulated workcell's virtual Kinect implements it (sim::CellCamera), and so does a driver for a
// real camera. Frames carry the cloud in the world frame (the camera's pose from the robot's
// calibration) and a time stamp.
#pragma once

#include <cstdint>

#include "hemline/core/camera.hpp"
#include "hemline/core/frame.hpp"

namespace hemline::robot {

class DepthSensor {
 public:
  virtual ~DepthSensor() = default;
  /// The camera's intrinsics and its pose in the world.
  virtual const Camera& camera() const = 0;
  /// The next frame. `noise_seed` makes a simulated sensor's noise reproducible (a trial passes
  /// fixed seeds); a real sensor ignores it.
  virtual Frame capture(std::uint64_t noise_seed) = 0;
};

}  // namespace hemline::robot
