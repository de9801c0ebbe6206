// A B-spline policy (thesis 6.2.3) executed in the head-centric space (6.2.2): φ = B(θ) from the
// back pole to the front pole, both hands mirrored, Δ fixed (1 cm), frames limited by a
// replaceable FrameLimit (default default_frame_limit()).
#pragma once

#include <span>
#include <vector>

#include "hemline/head/coordinates.hpp"

namespace hemline::head {

struct HandPath {
  std::vector<double> theta, phi;
  std::vector<HandFrame> left, right;
};

/// Samples the policy at `samples` evenly spaced θ in [0, π].
/// @throws InvalidArgument if the control points are fewer than 4 or outside [0, π/2], samples < 2,
///   or the ellipsoid / Δ are invalid.
HandPath head_policy_path(const Ellipsoid& e, std::span<const double> control, int samples = 91,
                          double delta = 0.01, const FrameLimit& limit = default_frame_limit());

}  // namespace hemline::head
