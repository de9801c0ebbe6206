#include "hemline/head/policy_path.hpp"

#include <numbers>

#include "hemline/core/error.hpp"
#include "hemline/policy/bspline.hpp"

namespace hemline::head {

HandPath head_policy_path(const Ellipsoid& e, std::span<const double> control, int samples,
                          double delta, const FrameLimit& limit) {
  constexpr double kPi = std::numbers::pi;
  require(samples >= 2, "head_policy_path: samples = ", samples, " must be >= 2");
  for (std::size_t i = 0; i < control.size(); ++i)
    require(control[i] >= 0 && control[i] <= kPi / 2, "head_policy_path: control point ", i, " = ",
            control[i], " outside [0, pi/2]");
  const policy::UniformBSpline spline(control, 0, kPi);
  HandPath path;
  for (int i = 0; i < samples; ++i) {
    const double theta = kPi * i / (samples - 1);
    // The spline stays in the hull of the control points; clamp rounding only.
    const double phi = std::clamp(spline(theta), 0.0, kPi / 2);
    const auto [l, r] = hand_frames(e, theta, phi, delta, limit);
    path.theta.push_back(theta);
    path.phi.push_back(phi);
    path.left.push_back(l);
    path.right.push_back(r);
  }
  return path;
}

}  // namespace hemline::head
