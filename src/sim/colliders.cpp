#include "hemline/sim/colliders.hpp"

#include <algorithm>
#include <cmath>

#include "hemline/core/error.hpp"

namespace hemline::sim {

namespace {

Vec3 any_unit_orthogonal(const Vec3& u) {
  const Vec3 t = std::abs(u.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return u.cross(t).normalized();
}

SurfacePoint around_point(const Vec3& c, double r, const Vec3& x) {
  const Vec3 d = x - c;
  const double len = d.norm();
  SurfacePoint s;
  s.normal = len > 0 ? Vec3(d / len) : Vec3::UnitZ();
  s.distance = len - r;
  s.point = c + r * s.normal;
  return s;
}

Vec3 closest_on_segment(const Vec3& a, const Vec3& b, const Vec3& x) {
  const Vec3 ab = b - a;
  const double t = std::clamp((x - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return a + t * ab;
}

SurfacePoint closest(const PlaneShape& p, const Vec3& x) {
  SurfacePoint s;
  s.normal = p.normal;
  s.distance = p.normal.dot(x) - p.offset;
  s.point = x - s.distance * p.normal;
  return s;
}

SurfacePoint closest(const SphereShape& p, const Vec3& x) {
  return around_point(p.center, p.radius, x);
}

SurfacePoint closest(const CapsuleShape& p, const Vec3& x) {
  return around_point(closest_on_segment(p.a, p.b, x), p.radius, x);
}

SurfacePoint closest(const CylinderShape& p, const Vec3& x) {
  const Vec3 axis = p.b - p.a;
  const double L = axis.norm();
  const Vec3 u = axis / L;
  const double t = (x - p.a).dot(u);
  const Vec3 radial = (x - p.a) - t * u;
  const double rho = radial.norm();
  const Vec3 rhat = rho > 0 ? Vec3(radial / rho) : any_unit_orthogonal(u);
  const double dr = rho - p.radius, dt = std::max(-t, t - L);
  SurfacePoint s;
  if (dr <= 0 && dt <= 0) {  // inside: nearest face
    if (dr > dt) {
      s.distance = dr;
      s.normal = rhat;
      s.point = p.a + t * u + p.radius * rhat;
    } else {
      s.distance = dt;
      s.normal = t < L / 2 ? Vec3(-u) : u;
      s.point = p.a + (t < L / 2 ? 0.0 : L) * u + radial;
    }
    return s;
  }
  const Vec3 q = p.a + std::clamp(t, 0.0, L) * u + std::min(rho, p.radius) * rhat;
  const Vec3 d = x - q;
  s.distance = d.norm();
  s.point = q;
  s.normal = s.distance > 0 ? Vec3(d / s.distance) : rhat;
  return s;
}

SurfacePoint closest(const BoxShape& p, const Vec3& x) {
  const Vec3 local = p.pose.inverse() * x;
  const Vec3& h = p.half_extents;
  const Vec3 q = local.cwiseMax(-h).cwiseMin(h);
  SurfacePoint s;
  if (q != local) {
    const Vec3 d = local - q;
    s.distance = d.norm();
    s.point = p.pose * q;
    s.normal = p.pose.linear() * (d / s.distance);
    return s;
  }
  int axis = 0;
  double best = h[0] - std::abs(local[0]);
  for (int i = 1; i < 3; ++i)
    if (h[i] - std::abs(local[i]) < best) {
      best = h[i] - std::abs(local[i]);
      axis = i;
    }
  Vec3 n = Vec3::Zero();
  n[axis] = local[axis] >= 0 ? 1 : -1;
  Vec3 face = local;
  face[axis] = n[axis] * h[axis];
  s.distance = -best;
  s.point = p.pose * face;
  s.normal = p.pose.linear() * n;
  return s;
}

// Closest point on the ellipsoid Σ y_i²/e_i² = 1 to q (local frame): y_i = e_i² q_i / (t + e_i²)
// where t solves F(t) = Σ (e_i q_i / (t + e_i²))² − 1 = 0, t > −min e_i² (F decreasing).
SurfacePoint closest(const EllipsoidShape& p, const Vec3& x) {
  const Vec3 q = p.axes.transpose() * (x - p.center);
  const Vec3 e2 = p.radii.cwiseProduct(p.radii);
  const double emin2 = e2.minCoeff();
  auto F = [&](double t, double* dF) {
    double f = -1, d = 0;
    for (int i = 0; i < 3; ++i) {
      const double r = p.radii[i] * q[i] / (t + e2[i]);
      f += r * r;
      d += -2 * r * r / (t + e2[i]);
    }
    if (dF) *dF = d;
    return f;
  };
  double lo = -emin2, hi = p.radii.maxCoeff() * q.norm() + 1e-300;
  double t = std::max(0.0, (q.norm() - p.radii.maxCoeff()) * std::sqrt(emin2));
  if (F(0, nullptr) < 0) t = -0.5 * emin2;  // inside
  for (int it = 0; it < 100; ++it) {
    double d = 0;
    const double f = F(t, &d);
    if (f > 0)
      lo = t;
    else
      hi = t;
    if (std::abs(f) < 1e-13 || hi - lo < 1e-15 * (1 + std::abs(t))) break;
    double next = d < 0 ? t - f / d : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    t = next;
  }
  Vec3 y;
  for (int i = 0; i < 3; ++i) y[i] = e2[i] * q[i] / (t + e2[i]);
  SurfacePoint s;
  const Vec3 grad = y.cwiseQuotient(e2);
  const Vec3 n_local = grad.norm() > 0 ? Vec3(grad.normalized()) : Vec3::UnitZ();
  const double inside = q.cwiseQuotient(p.radii).squaredNorm() < 1 ? -1 : 1;
  s.point = p.center + p.axes * y;
  s.normal = p.axes * n_local;
  s.distance = inside * (q - y).norm();
  return s;
}

}  // namespace

SurfacePoint closest_surface_point(const Shape& shape, const Vec3& x) {
  return std::visit([&](const auto& s) { return closest(s, x); }, shape);
}

void validate(const Shape& shape) {
  std::visit(
      [](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, PlaneShape>) {
          require(s.normal.allFinite() && std::abs(s.normal.norm() - 1) < 1e-9 &&
                      std::isfinite(s.offset),
                  "PlaneShape: normal must be a finite unit vector, offset finite");
        } else if constexpr (std::is_same_v<T, SphereShape>) {
          require(s.center.allFinite() && std::isfinite(s.radius) && s.radius > 0,
                  "SphereShape: radius = ", s.radius, " must be > 0, centre finite");
        } else if constexpr (std::is_same_v<T, CapsuleShape> || std::is_same_v<T, CylinderShape>) {
          require(s.a.allFinite() && s.b.allFinite() && (s.b - s.a).norm() > 0,
                  "capsule/cylinder: end points must be finite and distinct");
          require(std::isfinite(s.radius) && s.radius > 0, "capsule/cylinder: radius = ", s.radius,
                  " must be > 0");
        } else if constexpr (std::is_same_v<T, BoxShape>) {
          require(s.pose.matrix().allFinite() && s.half_extents.allFinite() &&
                      (s.half_extents.array() > 0).all(),
                  "BoxShape: half extents must be > 0, pose finite");
        } else {
          require(s.center.allFinite() && s.radii.allFinite() && (s.radii.array() > 0).all(),
                  "EllipsoidShape: radii must be > 0, centre finite");
          require((s.axes.transpose() * s.axes - Eigen::Matrix3d::Identity()).norm() < 1e-9,
                  "EllipsoidShape: axes must be orthonormal");
        }
      },
      shape);
}

}  // namespace hemline::sim
