#include "hemline/robot/primitive.hpp"

#include <cmath>
#include <limits>

#include "hemline/core/error.hpp"

namespace hemline::robot {

PrimitiveType parse_primitive_type(const std::string& n) {
  if (n == "box" || n == "cube") return PrimitiveType::kBox;
  if (n == "ellipsoid" || n == "sphere") return PrimitiveType::kEllipsoid;
  if (n == "cylinder") return PrimitiveType::kCylinder;
  if (n == "capsule") return PrimitiveType::kCapsule;
  if (n == "halfspace" || n == "plane") return PrimitiveType::kHalfSpace;
  fail("primitive type '", n,
       "' is unknown; allowed: box (cube), ellipsoid (sphere), cylinder, capsule, halfspace "
       "(plane)");
}

const char* to_string(PrimitiveType t) {
  switch (t) {
    case PrimitiveType::kBox:
      return "box";
    case PrimitiveType::kEllipsoid:
      return "ellipsoid";
    case PrimitiveType::kCylinder:
      return "cylinder";
    case PrimitiveType::kCapsule:
      return "capsule";
    case PrimitiveType::kHalfSpace:
      return "halfspace";
  }
  return "?";
}

void Primitive::validate(const std::string& who) const {
  const std::string w = who + ": primitive '" + description + "'";
  const Eigen::Matrix3d R = X_world_primitive.linear();
  require(R.allFinite() && X_world_primitive.translation().allFinite(), w, ": pose is not finite");
  const double ortho = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  require(ortho < 1e-6 && R.determinant() > 0, w,
          ": rotation is not a proper rotation (|R^T R - I| = ", ortho, ", det = ", R.determinant(),
          ")");
  if (type == PrimitiveType::kHalfSpace) return;
  require(extents.allFinite() && (extents.array() > 0).all(), w, ": extents (", extents.x(), ", ",
          extents.y(), ", ", extents.z(), ") must be finite and > 0");
  if (type == PrimitiveType::kCapsule) {
    require(std::abs(extents.x() - extents.y()) < 1e-12, w,
            ": a capsule's x and y extents (its diameter) must be equal");
    require(extents.z() >= extents.x(), w, ": a capsule's total length ", extents.z(),
            " is shorter than its diameter ", extents.x());
  }
}

bool Primitive::contains(const Eigen::Vector3d& p_world, double pad) const {
  if (!p_world.allFinite()) return false;
  return contains_local(X_world_primitive.inverse(Eigen::Isometry) * p_world, pad);
}

Eigen::AlignedBox3d Primitive::world_bounds(double pad) const {
  if (type == PrimitiveType::kHalfSpace) {
    const double inf = std::numeric_limits<double>::infinity();
    return Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-inf), Eigen::Vector3d::Constant(inf));
  }
  // Half-widths along the world axes of the (padded) local box enclosing the shape.
  const Eigen::Vector3d h = 0.5 * extents + Eigen::Vector3d::Constant(pad);
  const Eigen::Matrix3d R = X_world_primitive.linear();
  const Eigen::Vector3d w = R.cwiseAbs() * h;
  const Eigen::Vector3d c = X_world_primitive.translation();
  return Eigen::AlignedBox3d(c - w, c + w);
}

namespace {
Eigen::Isometry3d at(const Eigen::Vector3d& c) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = c;
  return X;
}
Primitive make(PrimitiveType t, std::string d, const Eigen::Isometry3d& X,
               const Eigen::Vector3d& e) {
  Primitive p{t, X, e, std::move(d)};
  p.validate("make primitive");
  return p;
}
}  // namespace

Primitive make_box(std::string d, const Eigen::Isometry3d& X, const Eigen::Vector3d& e) {
  return make(PrimitiveType::kBox, std::move(d), X, e);
}
Primitive make_ellipsoid(std::string d, const Eigen::Isometry3d& X, const Eigen::Vector3d& e) {
  return make(PrimitiveType::kEllipsoid, std::move(d), X, e);
}
Primitive make_sphere(std::string d, const Eigen::Vector3d& c, double r) {
  return make(PrimitiveType::kEllipsoid, std::move(d), at(c), Eigen::Vector3d::Constant(2 * r));
}
Primitive make_cylinder(std::string d, const Eigen::Isometry3d& X, double r, double len) {
  return make(PrimitiveType::kCylinder, std::move(d), X, {2 * r, 2 * r, len});
}
Primitive make_capsule(std::string d, const Eigen::Isometry3d& X, double r, double len) {
  return make(PrimitiveType::kCapsule, std::move(d), X, {2 * r, 2 * r, len + 2 * r});
}
Primitive make_halfspace(std::string d, const Eigen::Vector3d& point,
                         const Eigen::Vector3d& normal) {
  require(normal.allFinite() && normal.norm() > 1e-12,
          "make_halfspace: normal must be finite and non-zero");
  Eigen::Isometry3d X = at(point);
  X.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), normal.normalized())
                   .toRotationMatrix();
  return make(PrimitiveType::kHalfSpace, std::move(d), X, Eigen::Vector3d::Ones());
}

}  // namespace hemline::robot
