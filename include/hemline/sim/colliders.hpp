// Rigid collision shapes for the cloth simulator: closest surface point, outward normal and signed
// distance of a query point. Shapes are static or kinematic (their pose may change between steps).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <limits>
#include <memory>
#include <variant>
#include <vector>

#include "hemline/core/mesh.hpp"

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

/// A static triangle mesh (e.g. a scanned head), prepared once: a uniform grid of triangles and
/// angle-weighted pseudo-normals (Bærentzen & Aanæs 2005) for the sign, exact for closed meshes.
/// Queries look `search_radius` around the point; further away the distance is +inf.
class MeshCollider {
 public:
  /// @throws InvalidArgument on an invalid or degenerate mesh, or search_radius ≤ 0.
  explicit MeshCollider(const TriangleMesh& mesh, double search_radius = 0.05);
  struct Hit {
    double distance = std::numeric_limits<double>::infinity();  ///< signed (< 0 inside)
    Eigen::Vector3d point = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::UnitZ();
  };
  Hit closest(const Eigen::Vector3d& x) const;
  const TriangleMesh& mesh() const { return mesh_; }

 private:
  TriangleMesh mesh_;
  double radius_, cell_;
  Eigen::Vector3d origin_;
  Eigen::Vector3i dims_;
  std::vector<int> cell_start_, cell_tris_;
  std::vector<Eigen::Vector3d> face_n_, vertex_n_;
  std::vector<std::array<Eigen::Vector3d, 3>> edge_n_;  ///< per triangle, edge k = (v_k, v_k+1)
};

struct MeshShape {
  std::shared_ptr<const MeshCollider> collider;
};

using Shape = std::variant<PlaneShape, SphereShape, CapsuleShape, CylinderShape, BoxShape,
                           EllipsoidShape, MeshShape>;

/// Signed distance (negative inside), closest surface point and outward unit normal there.
struct SurfacePoint {
  double distance = 0;
  Vec3 point = Vec3::Zero(), normal = Vec3::UnitZ();
};
/// Exact for every shape (the ellipsoid by Newton iteration on the closest-point condition,
/// Eberly's formulation, to 1e-12 relative).
SurfacePoint closest_surface_point(const Shape& shape, const Vec3& x);

/// A sphere (centre, radius) enclosing the shape; radius = +inf for planes (unbounded).
struct BoundingSphere {
  Vec3 center = Vec3::Zero();
  double radius = std::numeric_limits<double>::infinity();
};
BoundingSphere bounding_sphere(const Shape& shape);
/// The shape moved by the rigid motion T (world frame).
/// @throws InvalidArgument for a mesh shape (mesh colliders are static) or a non-rigid T.
Shape transformed(const Shape& shape, const Eigen::Isometry3d& T);
/// @throws InvalidArgument on non-finite parameters, radii ≤ 0, a zero-length axis or normal, or
///   non-orthonormal ellipsoid axes.
void validate(const Shape& shape);

}  // namespace hemline::sim
