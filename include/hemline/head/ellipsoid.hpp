// The head's ellipsoid (thesis 6.2.1) and the exact distance of a point from it.
//
// An ellipsoid has centre C, orthonormal right-handed axes u, v, w (the columns of `axes`) and
// half lengths a, b, c along them (metres):  E = { C + R y : (y₀/a)² + (y₁/b)² + (y₂/c)² = 1 },
// R = [u v w]. For the head (6.2.2): u lateral, v back → front (the face at +v), w up.
//
// Point–ellipsoid distance (no closed form; thesis ref. [170], D. Eberly, "Distance from a Point
// to an Ellipse, an Ellipsoid, or a Hyperellipsoid", 2013): with y = Rᵀ(p − C) reflected into
// the first octant and the half lengths sorted e₀ ≥ e₁ ≥ e₂, the closest point is
//   xᵢ = rᵢ yᵢ / (s + rᵢ),  rᵢ = (eᵢ/e₂)²,
// where s is the unique root in [z₂ − 1, max(0, ‖(r₀z₀, r₁z₁, z₂)‖ − 1)] (zᵢ = yᵢ/eᵢ) of
//   F(s) = Σᵢ (rᵢ zᵢ / (s + rᵢ))² − 1,
// a convex decreasing function there; points on a coordinate plane reduce to the ellipse problem
// in the other two coordinates (or have a closed-form answer where that plane's ellipse is not
// reached), exactly as in Eberly's text. hemline finds the root with Newton steps from s = 0
// (the root for a point on the surface; for a convex decreasing F, steps from left of the root
// climb monotonically to it, and a first step from its right lands left of it), keeping Eberly's
// bracket and taking his bisection step whenever a Newton step would leave it; both stop at the
// floating-point root.
#pragma once

#include <Eigen/Core>

namespace hemline::head {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

struct Ellipsoid {
  Vec3 center = Vec3::Zero();
  Mat3 axes = Mat3::Identity();  ///< columns u, v, w
  double a = 0.08, b = 0.1, c = 0.1;
  Vec3 u() const { return axes.col(0); }
  Vec3 v() const { return axes.col(1); }
  Vec3 w() const { return axes.col(2); }
};
/// @throws InvalidArgument if a, b, c are not finite and > 0, or the axes are not orthonormal and
///   right-handed (within 1e-9), or the centre is not finite.
void validate(const Ellipsoid& e);

struct ClosestPoint {
  Vec3 point;           ///< on the surface (world frame)
  double distance = 0;  ///< ‖p − point‖ (m), ≥ 0
  bool inside = false;  ///< p lies strictly inside the ellipsoid
};

/// The closest surface point to `p_local` of the axis-aligned ellipsoid centred at the origin with
/// half lengths `half` (any order, each > 0) — the kernel, no checks (non-finite input gives
/// non-finite output).
ClosestPoint closest_point_local(const Vec3& half, const Vec3& p_local);

/// The closest point of the ellipsoid's surface to `p` (world frame) and its distance.
/// @throws InvalidArgument if the ellipsoid is invalid (validate()) or p is not finite.
ClosestPoint closest_point(const Ellipsoid& e, const Vec3& p);
/// closest_point(e, p).distance.
double distance(const Ellipsoid& e, const Vec3& p);

/// The ellipsoid frame's coordinates of a world point: Rᵀ(p − C).
inline Vec3 to_local(const Ellipsoid& e, const Vec3& p) {
  return e.axes.transpose() * (p - e.center);
}

}  // namespace hemline::head
