// The head-centric state space of thesis 6.2.2: hand positions in spherical coordinates on the
// head ellipsoid (eq. 6.5) and hand frames from the normalised gradients (eqs. 6.6–6.7).
//
// Frames and conventions: the ellipsoid has centre C, orthonormal right-handed axes u (lateral),
// v (back → front: the face is at +v), w (up) with half lengths a, b, c (metres). θ ∈ [0, π] is the
// angle between −v and the hand position (0 = back pole, π = front pole); φ ∈ [0, π/2] the azimuth
// from the lateral axis towards the top; Δ ≥ 0 the distance of the finger tips from the surface
// (fixed to 1 cm in the thesis). The two hands are mirror images across the vw-plane:
// robot::Hand::Right takes the + of eq. 6.5 (side +u), robot::Hand::Left the −.
#pragma once

#include <Eigen/Core>
#include <functional>

#include "hemline/head/ellipsoid.hpp"
#include "hemline/robot/robot.hpp"

namespace hemline::head {

/// The hand frame of eqs. 6.6–6.7: position Q, orientation vector o, pull vector p (along the
/// meridian, towards the front), n = o × p. o and p are orthonormalised by rotating them by equal
/// and opposite angles about n.
struct HandFrame {
  Vec3 position, o, p, n;
};

/// Eq. 6.5 without any limit.
/// @throws InvalidArgument if θ ∉ [0, π], φ ∉ [0, π/2], Δ < 0 or a value is not finite.
Vec3 hand_position(const Ellipsoid& e, double theta, double phi, double delta, robot::Hand hand);
/// Eqs. 6.5–6.7 (at the poles, where ∇_φ Q vanishes, the limit direction is used).
HandFrame hand_frame(const Ellipsoid& e, double theta, double phi, double delta, robot::Hand hand);

/// A replaceable constraint on a pair of hand frames (left, right) at (θ, φ): the thesis's
/// workspace-limit handling whose details are "out of the scope of this thesis".
using FrameLimit = std::function<void(HandFrame& left, HandFrame& right, const Ellipsoid& e,
                                      double theta, double phi)>;

/// The default limits of 6.2.2, documented: (1) the lateral offset of each hand is at least half
/// of `min_hand_distance` (the hands stay ≥ 5 cm apart even at the poles, where eq. 6.5 would put
/// both at one point); (2) in the back half (θ < π/2) the pull vector's elevation above the
/// uv-plane is at most `max_up` — the frame is rotated about n, keeping it tangent to the head;
/// (3) in the front half the pull vector's depression is at most `max_down` — p is rotated about o,
/// leaving the orientation vector unchanged.
/// @throws InvalidArgument if min_hand_distance < 0 or an angle is outside [0, π/2].
FrameLimit default_frame_limit(double min_hand_distance = 0.05, double max_up = 1.0,
                               double max_down = 1.0);

/// Both hand frames at (θ, φ, Δ) with `limit` applied (none if empty).
std::pair<HandFrame, HandFrame> hand_frames(const Ellipsoid& e, double theta, double phi,
                                            double delta, const FrameLimit& limit);

}  // namespace hemline::head
