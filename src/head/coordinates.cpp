#include "hemline/head/coordinates.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "hemline/core/error.hpp"

namespace hemline::head {

namespace {

constexpr double kPi = std::numbers::pi;

void check_coordinates(const char* fn, double theta, double phi, double delta) {
  require(std::isfinite(theta) && theta >= 0 && theta <= kPi, fn, ": theta = ", theta,
          " must be in [0, pi]");
  require(std::isfinite(phi) && phi >= 0 && phi <= kPi / 2, fn, ": phi = ", phi,
          " must be in [0, pi/2]");
  require(std::isfinite(delta) && delta >= 0, fn, ": delta = ", delta, " must be finite and >= 0");
}

double sign_of(robot::Hand h) {
  return h == robot::Hand::Right ? 1.0 : -1.0;
}

// Rotates `x` about the unit `axis` by `angle` (Rodrigues).
Vec3 rotate(const Vec3& x, const Vec3& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis) * x;
}

// The rotation angle β about `axis` (⟂ x) that brings the elevation of x (its w component) to
// sin_target, the smallest |β| if reachable, else the angle that comes closest.
double angle_to_elevation(const Vec3& x, const Vec3& axis, const Vec3& up, double sin_target) {
  const double A = x.dot(up), B = axis.cross(x).dot(up);
  const double R = std::hypot(A, B);
  const double gamma = std::atan2(B, A);
  if (R <= sin_target) return gamma;         // closest: maximum elevation
  if (-R >= sin_target) return gamma + kPi;  // closest: minimum elevation
  const double d = std::acos(sin_target / R);
  double b1 = gamma + d, b2 = gamma - d;
  auto wrap = [](double t) { return std::remainder(t, 2 * kPi); };
  b1 = wrap(b1);
  b2 = wrap(b2);
  return std::abs(b1) < std::abs(b2) ? b1 : b2;
}

}  // namespace

Vec3 hand_position(const Ellipsoid& e, double theta, double phi, double delta, robot::Hand hand) {
  validate(e);
  check_coordinates("hand_position", theta, phi, delta);
  const double s = sign_of(hand);
  return e.center + s * (e.a + delta) * std::sin(theta) * std::cos(phi) * e.u() -
         (e.b + delta) * std::cos(theta) * e.v() +
         (e.c + delta) * std::sin(theta) * std::sin(phi) * e.w();
}

HandFrame hand_frame(const Ellipsoid& e, double theta, double phi, double delta, robot::Hand hand) {
  HandFrame f;
  f.position = hand_position(e, theta, phi, delta, hand);
  const double s = sign_of(hand);
  const double A = e.a + delta, B = e.b + delta, Cc = e.c + delta;
  // Eq. 6.6 without the sin θ factor (it only scales, and vanishes at the poles).
  Vec3 o = s * A * std::sin(phi) * e.u() - Cc * std::cos(phi) * e.w();
  // Eq. 6.7.
  Vec3 p = s * A * std::cos(theta) * std::cos(phi) * e.u() + B * std::sin(theta) * e.v() +
           Cc * std::cos(theta) * std::sin(phi) * e.w();
  o.normalize();
  p.normalize();
  // Equal and opposite rotations about n: o' = (s + d)/√2, p' = (s − d)/√2 with the bisector s
  // and the difference direction d of the unit vectors (s ⟂ d).
  const Vec3 bis = (o + p).normalized(), dif = (o - p).normalized();
  f.o = (bis + dif) / std::sqrt(2.0);
  f.p = (bis - dif) / std::sqrt(2.0);
  f.n = f.o.cross(f.p);
  return f;
}

FrameLimit default_frame_limit(double min_hand_distance, double max_up, double max_down) {
  require(std::isfinite(min_hand_distance) && min_hand_distance >= 0,
          "default_frame_limit: min_hand_distance = ", min_hand_distance, " must be >= 0");
  require(max_up >= 0 && max_up <= kPi / 2, "default_frame_limit: max_up = ", max_up,
          " must be in [0, pi/2]");
  require(max_down >= 0 && max_down <= kPi / 2, "default_frame_limit: max_down = ", max_down,
          " must be in [0, pi/2]");
  return [=](HandFrame& left, HandFrame& right, const Ellipsoid& e, double theta, double) {
    const Vec3 u = e.u(), up = e.w();
    for (HandFrame* f : {&left, &right}) {
      const double side = f == &right ? 1.0 : -1.0;
      const double lateral = (f->position - e.center).dot(u) * side;
      if (lateral < min_hand_distance / 2)
        f->position += side * (min_hand_distance / 2 - lateral) * u;
      const double elevation = std::asin(std::clamp(f->p.dot(up), -1.0, 1.0));
      if (theta < kPi / 2 && elevation > max_up) {
        const double beta = angle_to_elevation(f->p, f->n, up, std::sin(max_up));
        f->p = rotate(f->p, f->n, beta);
        f->o = rotate(f->o, f->n, beta);
      } else if (theta >= kPi / 2 && elevation < -max_down) {
        const double beta = angle_to_elevation(f->p, f->o, up, -std::sin(max_down));
        f->p = rotate(f->p, f->o, beta);
        f->n = f->o.cross(f->p);
      }
    }
  };
}

std::pair<HandFrame, HandFrame> hand_frames(const Ellipsoid& e, double theta, double phi,
                                            double delta, const FrameLimit& limit) {
  HandFrame left = hand_frame(e, theta, phi, delta, robot::Hand::Left);
  HandFrame right = hand_frame(e, theta, phi, delta, robot::Hand::Right);
  if (limit) limit(left, right, e, theta, phi);
  return {left, right};
}

}  // namespace hemline::head
