// Rigid collision shapes for the cloth simulator: closest surface point, outward normal and signed
// distance of a query point. Shapes are static or kinematic (their pose may change between steps).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <variant>

namespace hemline::sim {

using Vec3 = Eigen::Vector3d;

struct PlaneShape {
  Vec3 normal = Vec3::UnitZ();  ///< unit, pointing out of the solid half space
  double offset = 0;            ///< the plane is {x : normal·x = offset}
};
struct SphereShape {
  Vec3 center = Vec3::Zero();
  double radius = 0.1;
};
struct CapsuleShape {  ///< segment a–b swept by a sphere (fingers, rods)
  Vec3 a = Vec3::Zero(), b = Vec3::UnitZ();
  double radius = 0.01;
};
struct CylinderShape {  ///< finite, capped cylinder with axis a–b (hat stand, rod)
  Vec3 a = Vec3::Zero(), b = Vec3::UnitZ();
  double radius = 0.01;
};
struct BoxShape {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< box frame → world
  Vec3 half_extents = Vec3::Constant(0.1);
};
struct EllipsoidShape {  ///< a head: centre, axes (columns, orthonormal), half lengths
  Vec3 center = Vec3::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Vec3 radii = Vec3(0.08, 0.1, 0.1);
};

using Shape =
    std::variant<PlaneShape, SphereShape, CapsuleShape, CylinderShape, BoxShape, EllipsoidShape>;

/// Signed distance (negative inside), closest surface point and outward unit normal there.
struct SurfacePoint {
  double distance = 0;
  Vec3 point = Vec3::Zero(), normal = Vec3::UnitZ();
};
/// Exact for every shape (the ellipsoid by Newton iteration on the closest-point condition,
/// Eberly's formulation, to 1e-12 relative).
SurfacePoint closest_surface_point(const Shape& shape, const Vec3& x);

/// @throws InvalidArgument on non-finite parameters, radii ≤ 0, a zero-length axis or normal, or
///   non-orthonormal ellipsoid axes.
void validate(const Shape& shape);

}  // namespace hemline::sim
