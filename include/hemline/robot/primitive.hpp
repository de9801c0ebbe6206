// The one shape vocabulary of hemline: box ("cube"), ellipsoid ("sphere"), cylinder, capsule and
// half-space, each with a pose in the world, full extents in metres and a description string.
// The robot's collision geometry (model.hpp), the semantic filter's primitives (thesis 4.1.2,
// matched by their description with a regular expression), the workcell's objects and colliders
// (sim::collider_shape) and the analytic test scenes (SyntheticScene) are all Primitives.
//
// Shapes in the primitive's own frame (x, y, z = its axes, centred at its origin), with full
// extents (ex, ey, ez):
//   box        |x| <= ex/2, |y| <= ey/2, |z| <= ez/2
//   ellipsoid  (x/(ex/2))² + (y/(ey/2))² + (z/(ez/2))² <= 1      (a sphere when ex = ey = ez)
//   cylinder   (x/(ex/2))² + (y/(ey/2))² <= 1 and |z| <= ez/2     (axis z; elliptic if ex != ey)
//   capsule    distance to the segment z ∈ [−(ez−ex)/2, (ez−ex)/2] on the z axis <= ex/2
//              (ex = ey = diameter, ez = total length including both caps, ez >= ex)
//   half-space z <= 0 (the primitive's z axis is the outward normal; extents unused)
// Surfaces count as inside. A padding p >= 0 grows every shape by p in every direction
// (semi-axes + p for boxes, cylinders and ellipsoids; radius + p for capsules; z <= p for
// half-spaces). Invalid (NaN) points are inside no primitive.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace hemline::robot {

enum class PrimitiveType { kBox, kEllipsoid, kCylinder, kCapsule, kHalfSpace };

/// "box" (or "cube"), "ellipsoid" (or "sphere"), "cylinder", "capsule", "halfspace" (or "plane").
/// @throws InvalidArgument for other names.
PrimitiveType parse_primitive_type(const std::string& name);
const char* to_string(PrimitiveType t);

struct Primitive {
  PrimitiveType type = PrimitiveType::kBox;
  Eigen::Isometry3d X_world_primitive = Eigen::Isometry3d::Identity();
  Eigen::Vector3d extents = Eigen::Vector3d::Ones();  ///< full extents, metres
  std::string description;

  /// @throws InvalidArgument (naming `who` and the description) for non-finite or non-positive
  /// extents (except half-spaces), a capsule shorter than its diameter or with ex != ey, or a pose
  /// whose rotation is not orthonormal (1e-6).
  void validate(const std::string& who) const;

  /// Is the world point p inside (padding p >= 0)? False for non-finite points.
  bool contains(const Eigen::Vector3d& p_world, double padding = 0.0) const;
  /// Inside test in the primitive's frame (p = X_world_primitive⁻¹ · p_world).
  bool contains_local(const Eigen::Vector3d& p, double padding = 0.0) const;
  /// World-axis-aligned bounds of the padded primitive (unbounded for half-spaces).
  Eigen::AlignedBox3d world_bounds(double padding = 0.0) const;
};

/// Where a ray first meets a primitive's surface.
struct RayHit {
  double t = 0;                                       ///< the ray's parameter: origin + t · dir
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< outward unit normal there (world)
};
/// The first intersection with t > t_min of the ray origin + t · dir (dir need not be unit; t is
/// in its units) with the primitive's surface (unpadded), exact for every type: the slab test
/// for boxes, quadratics in the primitive's frame for ellipsoids, cylinders (side and caps) and
/// capsules (side and end spheres), the plane for half-spaces. A ray from inside hits the
/// surface on its way out. nullopt: no intersection (or dir = 0).
std::optional<RayHit> ray_hit(const Primitive& p, const Eigen::Vector3d& origin,
                              const Eigen::Vector3d& dir, double t_min = 0.0);

Primitive make_box(std::string description, const Eigen::Isometry3d& X,
                   const Eigen::Vector3d& extents);
Primitive make_ellipsoid(std::string description, const Eigen::Isometry3d& X,
                         const Eigen::Vector3d& extents);
Primitive make_sphere(std::string description, const Eigen::Vector3d& center, double radius);
/// Cylinder along its z axis: radius and full length.
Primitive make_cylinder(std::string description, const Eigen::Isometry3d& X, double radius,
                        double length);
/// Capsule along its z axis: radius and the length of its cylindrical part (total = length + 2r).
Primitive make_capsule(std::string description, const Eigen::Isometry3d& X, double radius,
                       double length);
/// Half-space {p : n·(p − point) <= 0} with outward normal n (any length > 0).
Primitive make_halfspace(std::string description, const Eigen::Vector3d& point,
                         const Eigen::Vector3d& normal);

// Inline: the filter's inner loop calls it once per point and primitive.
inline bool Primitive::contains_local(const Eigen::Vector3d& p, double pad) const {
  const Eigen::Vector3d h = 0.5 * extents;
  switch (type) {
    case PrimitiveType::kBox:
      return std::abs(p.x()) <= h.x() + pad && std::abs(p.y()) <= h.y() + pad &&
             std::abs(p.z()) <= h.z() + pad;
    case PrimitiveType::kEllipsoid: {
      const Eigen::Vector3d q = p.cwiseQuotient(h + Eigen::Vector3d::Constant(pad));
      return q.squaredNorm() <= 1.0;
    }
    case PrimitiveType::kCylinder: {
      const double a = p.x() / (h.x() + pad), b = p.y() / (h.y() + pad);
      return a * a + b * b <= 1.0 && std::abs(p.z()) <= h.z() + pad;
    }
    case PrimitiveType::kCapsule: {
      const double r = h.x(), half = h.z() - r;
      const double z = std::clamp(p.z(), -half, half);
      const double dx = p.x(), dy = p.y(), dz = p.z() - z;
      return dx * dx + dy * dy + dz * dz <= (r + pad) * (r + pad);
    }
    case PrimitiveType::kHalfSpace:
      return p.z() <= pad;
  }
  return false;
}

}  // namespace hemline::robot
