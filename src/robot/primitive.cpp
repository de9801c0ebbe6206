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

namespace {

// Smallest root t > t_min of a t² + b t + c = 0 (a > 0), or NaN.
double first_root(double a, double b, double c, double t_min) {
  const double disc = b * b - 4 * a * c;
  if (disc < 0 || a <= 0) return NAN;
  const double s = std::sqrt(disc);
  // Numerically stable pair of roots.
  const double q = -0.5 * (b + (b >= 0 ? s : -s));
  double t0 = q / a, t1 = q != 0 ? c / q : t0;
  if (t0 > t1) std::swap(t0, t1);
  if (t0 > t_min) return t0;
  if (t1 > t_min) return t1;
  return NAN;
}

struct Candidate {
  double t = std::numeric_limits<double>::infinity();
  Eigen::Vector3d n_local = Eigen::Vector3d::UnitZ();
  void offer(double tt, const Eigen::Vector3d& n) {
    if (std::isfinite(tt) && tt < t) t = tt, n_local = n;
  }
};

}  // namespace

std::optional<RayHit> ray_hit(const Primitive& p, const Eigen::Vector3d& origin,
                              const Eigen::Vector3d& dir, double t_min) {
  if (!origin.allFinite() || !dir.allFinite() || dir.squaredNorm() == 0) return std::nullopt;
  const Eigen::Isometry3d& X = p.X_world_primitive;
  const Eigen::Matrix3d R = X.linear();
  const Eigen::Vector3d o = R.transpose() * (origin - X.translation());
  const Eigen::Vector3d d = R.transpose() * dir;
  const Eigen::Vector3d h = 0.5 * p.extents;
  Candidate c;
  switch (p.type) {
    case PrimitiveType::kBox: {
      // Each face: the plane x_k = ±h_k, the hit inside the other two slabs.
      for (int k = 0; k < 3; ++k) {
        if (d[k] == 0) continue;
        for (double sgn : {-1.0, 1.0}) {
          const double t = (sgn * h[k] - o[k]) / d[k];
          if (!(t > t_min)) continue;
          const Eigen::Vector3d q = o + t * d;
          bool inside = true;
          for (int j = 0; j < 3; ++j)
            if (j != k && std::abs(q[j]) > h[j]) inside = false;
          if (inside) c.offer(t, sgn * Eigen::Vector3d::Unit(k));
        }
      }
      break;
    }
    case PrimitiveType::kEllipsoid: {
      const Eigen::Vector3d os = o.cwiseQuotient(h), ds = d.cwiseQuotient(h);
      const double t = first_root(ds.squaredNorm(), 2 * os.dot(ds), os.squaredNorm() - 1, t_min);
      if (std::isfinite(t)) {
        const Eigen::Vector3d q = o + t * d;
        c.offer(t, q.cwiseQuotient(h.cwiseProduct(h)).normalized());
      }
      break;
    }
    case PrimitiveType::kCylinder: {
      const Eigen::Vector2d os(o.x() / h.x(), o.y() / h.y()), ds(d.x() / h.x(), d.y() / h.y());
      // The side: the first root whose z is within the caps (else the second).
      const double a = ds.squaredNorm(), b = 2 * os.dot(ds), cc = os.squaredNorm() - 1;
      for (double tlo = t_min; a > 0;) {
        const double t = first_root(a, b, cc, tlo);
        if (!std::isfinite(t)) break;
        const Eigen::Vector3d q = o + t * d;
        if (std::abs(q.z()) <= h.z()) {
          c.offer(
              t, Eigen::Vector3d(q.x() / (h.x() * h.x()), q.y() / (h.y() * h.y()), 0).normalized());
          break;
        }
        tlo = t;
      }
      if (d.z() != 0)
        for (double sgn : {-1.0, 1.0}) {
          const double t = (sgn * h.z() - o.z()) / d.z();
          if (!(t > t_min)) continue;
          const Eigen::Vector3d q = o + t * d;
          const double u = q.x() / h.x(), v = q.y() / h.y();
          if (u * u + v * v <= 1) c.offer(t, sgn * Eigen::Vector3d::UnitZ());
        }
      break;
    }
    case PrimitiveType::kCapsule: {
      const double r = h.x(), half = h.z() - r;
      const double a = d.x() * d.x() + d.y() * d.y();
      const double b = 2 * (o.x() * d.x() + o.y() * d.y());
      const double cc = o.x() * o.x() + o.y() * o.y() - r * r;
      for (double tlo = t_min; a > 0;) {
        const double t = first_root(a, b, cc, tlo);
        if (!std::isfinite(t)) break;
        const Eigen::Vector3d q = o + t * d;
        if (std::abs(q.z()) <= half) {
          c.offer(t, Eigen::Vector3d(q.x(), q.y(), 0).normalized());
          break;
        }
        tlo = t;
      }
      for (double sgn : {-1.0, 1.0}) {
        const Eigen::Vector3d e(0, 0, sgn * half);
        const Eigen::Vector3d oe = o - e;
        for (double tlo = t_min;;) {
          const double t =
              first_root(d.squaredNorm(), 2 * oe.dot(d), oe.squaredNorm() - r * r, tlo);
          if (!std::isfinite(t)) break;
          const Eigen::Vector3d q = o + t * d;
          if (sgn * q.z() >= half) {  // on the cap's own half of its sphere
            c.offer(t, (q - e).normalized());
            break;
          }
          tlo = t;
        }
      }
      break;
    }
    case PrimitiveType::kHalfSpace: {
      if (d.z() != 0) {
        const double t = -o.z() / d.z();
        if (t > t_min) c.offer(t, Eigen::Vector3d::UnitZ());
      }
      break;
    }
  }
  if (!std::isfinite(c.t)) return std::nullopt;
  return RayHit{c.t, R * c.n_local};
}

}  // namespace hemline::robot
