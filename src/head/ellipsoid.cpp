#include "hemline/head/ellipsoid.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "hemline/core/error.hpp"

namespace hemline::head {

namespace {

// The root s of F(s) = Σᵢ (rᵢ zᵢ / (s + rᵢ))² − 1 (rₙ₋₁ = 1) in Eberly's bracket, g = Σ zᵢ² − 1.
template <int N>
double root(const std::array<double, N>& r, const std::array<double, N>& z, double g) {
  std::array<double, N> n;
  double nn = 0;
  for (int i = 0; i < N; ++i) {
    n[i] = r[i] * z[i];
    nn += n[i] * n[i];
  }
  double lo = z[N - 1] - 1;
  double hi = g < 0 ? 0.0 : std::sqrt(nn) - 1;
  // Start at s = 0 (F(0) = g: the root for a point on the surface, close to it for the points
  // near it that a fit sees); a first Newton step from the right of the root lands left of it,
  // and the steps then climb monotonically.
  double s = std::clamp(0.0, lo, hi);
  for (int it = 0; it < 256; ++it) {
    double f = -1, df = 0;
    for (int i = 0; i < N; ++i) {
      const double q = n[i] / (s + r[i]);
      f += q * q;
      df -= 2 * q * q / (s + r[i]);
    }
    if (f == 0) return s;
    if (f > 0)
      lo = std::max(lo, s);
    else
      hi = std::min(hi, s);
    double next = df < 0 ? s - f / df : lo;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // Eberly's bisection step
    if (next == s || !(hi > lo)) return s;
    if (std::abs(next - s) <=
        4 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(s)))
      return next;
    s = next;
  }
  return s;
}

// Eberly's DistancePointEllipse: e0 ≥ e1 > 0, y0, y1 ≥ 0; the closest point (x0, x1).
void ellipse(double e0, double e1, double y0, double y1, double& x0, double& x1) {
  if (y1 > 0) {
    if (y0 > 0) {
      const double z0 = y0 / e0, z1 = y1 / e1, g = z0 * z0 + z1 * z1 - 1;
      if (g != 0) {
        const double r0 = (e0 / e1) * (e0 / e1);
        const double s = root<2>({r0, 1.0}, {z0, z1}, g);
        x0 = r0 * y0 / (s + r0);
        x1 = y1 / (s + 1);
      } else {
        x0 = y0;
        x1 = y1;
      }
    } else {
      x0 = 0;
      x1 = e1;
    }
  } else {
    const double numer0 = e0 * y0, denom0 = e0 * e0 - e1 * e1;
    if (numer0 < denom0) {
      const double xde0 = numer0 / denom0;
      x0 = e0 * xde0;
      x1 = e1 * std::sqrt(std::max(0.0, 1 - xde0 * xde0));
    } else {
      x0 = e0;
      x1 = 0;
    }
  }
}

// Eberly's DistancePointEllipsoid: e0 ≥ e1 ≥ e2 > 0, y ≥ 0 componentwise.
Vec3 ellipsoid(const std::array<double, 3>& e, const std::array<double, 3>& y) {
  Vec3 x;
  if (y[2] > 0) {
    if (y[1] > 0) {
      if (y[0] > 0) {
        const std::array<double, 3> z{y[0] / e[0], y[1] / e[1], y[2] / e[2]};
        const double g = z[0] * z[0] + z[1] * z[1] + z[2] * z[2] - 1;
        if (g != 0) {
          const std::array<double, 3> r{(e[0] / e[2]) * (e[0] / e[2]),
                                        (e[1] / e[2]) * (e[1] / e[2]), 1.0};
          const double s = root<3>(r, z, g);
          for (int i = 0; i < 3; ++i) x[i] = r[i] * y[i] / (s + r[i]);
        } else {
          x = Vec3(y[0], y[1], y[2]);
        }
      } else {
        x[0] = 0;
        ellipse(e[1], e[2], y[1], y[2], x[1], x[2]);
      }
    } else if (y[0] > 0) {
      x[1] = 0;
      ellipse(e[0], e[2], y[0], y[2], x[0], x[2]);
    } else {
      x = Vec3(0, 0, e[2]);
    }
  } else {
    const double denom0 = e[0] * e[0] - e[2] * e[2], denom1 = e[1] * e[1] - e[2] * e[2];
    const double numer0 = e[0] * y[0], numer1 = e[1] * y[1];
    if (numer0 < denom0 && numer1 < denom1) {
      const double xde0 = numer0 / denom0, xde1 = numer1 / denom1;
      const double discr = 1 - xde0 * xde0 - xde1 * xde1;
      if (discr > 0) return {e[0] * xde0, e[1] * xde1, e[2] * std::sqrt(discr)};
    }
    x[2] = 0;
    ellipse(e[0], e[1], y[0], y[1], x[0], x[1]);
  }
  return x;
}

}  // namespace

void validate(const Ellipsoid& e) {
  for (const auto& [name, v] : {std::pair{"a", e.a}, {"b", e.b}, {"c", e.c}})
    require(std::isfinite(v) && v > 0, "Ellipsoid: ", name, " = ", v, " must be finite and > 0");
  require(e.center.allFinite(), "Ellipsoid: the centre is not finite");
  require(e.axes.allFinite() && (e.axes.transpose() * e.axes - Mat3::Identity()).norm() < 1e-9 &&
              e.axes.determinant() > 0,
          "Ellipsoid: axes (u, v, w) must be orthonormal and right-handed");
}

ClosestPoint closest_point_local(const Vec3& half, const Vec3& p) {
  // Sort the axes by decreasing half length and reflect into the first octant.
  std::array<int, 3> order{0, 1, 2};
  std::sort(order.begin(), order.end(), [&](int i, int j) { return half[i] > half[j]; });
  std::array<double, 3> e, y;
  for (int k = 0; k < 3; ++k) {
    e[k] = half[order[k]];
    y[k] = std::abs(p[order[k]]);
  }
  const Vec3 x = ellipsoid(e, y);
  ClosestPoint out;
  for (int k = 0; k < 3; ++k) out.point[order[k]] = std::copysign(x[k], p[order[k]]);
  out.distance = (p - out.point).norm();
  out.inside = p.cwiseQuotient(half).squaredNorm() < 1;
  return out;
}

ClosestPoint closest_point(const Ellipsoid& e, const Vec3& p) {
  validate(e);
  require(p.allFinite(), "closest_point: the point (", p.transpose(), ") is not finite");
  ClosestPoint c = closest_point_local(Vec3(e.a, e.b, e.c), to_local(e, p));
  c.point = e.center + e.axes * c.point;
  return c;
}

double distance(const Ellipsoid& e, const Vec3& p) {
  return closest_point(e, p).distance;
}

}  // namespace hemline::head
