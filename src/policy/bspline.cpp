#include "hemline/policy/bspline.hpp"

#include <algorithm>
#include <cmath>

#include "hemline/core/error.hpp"

namespace hemline::policy {

UniformBSpline::UniformBSpline(std::span<const double> control, double t0, double t1)
    : control_(control.begin(), control.end()), t0_(t0), t1_(t1) {
  require(control.size() >= 4, "UniformBSpline: ", control.size(),
          " control points given, a cubic B-spline needs N >= 4");
  for (std::size_t i = 0; i < control.size(); ++i)
    require(std::isfinite(control[i]), "UniformBSpline: control point ", i, " = ", control[i],
            " is not finite");
  require(std::isfinite(t0) && std::isfinite(t1) && t1 > t0, "UniformBSpline: domain [", t0, ", ",
          t1, "] must be finite with t1 > t0");
  const int n = static_cast<int>(control.size());
  const int pieces = n - 3;
  knots_.assign(4, t0);
  for (int i = 1; i < pieces; ++i) knots_.push_back(t0 + (t1 - t0) * i / pieces);
  for (int i = 0; i < 4; ++i) knots_.push_back(t1);
}

int UniformBSpline::span_of(double t) const {
  require(std::isfinite(t) && t >= t0_ && t <= t1_, "UniformBSpline: t = ", t, " outside [", t0_,
          ", ", t1_, "]");
  const int n = size();
  // Knot span index k with knots[k] <= t < knots[k+1], k in [3, n-1].
  const int pieces = n - 3;
  int piece = static_cast<int>(std::floor((t - t0_) / (t1_ - t0_) * pieces));
  piece = std::clamp(piece, 0, pieces - 1);  // t = t1 belongs to the last piece
  return piece + 3;
}

double UniformBSpline::operator()(double t) const {
  const int k = span_of(t);
  double d[4];
  for (int j = 0; j < 4; ++j) d[j] = control_[k - 3 + j];
  for (int r = 1; r <= 3; ++r) {
    for (int j = 3; j >= r; --j) {
      const int i = k - 3 + j;
      const double den = knots_[i + 4 - r] - knots_[i];
      const double a = den > 0 ? (t - knots_[i]) / den : 0.0;
      d[j] = (1 - a) * d[j - 1] + a * d[j];
    }
  }
  return d[3];
}

double UniformBSpline::derivative(double t) const {
  // Derivative of a degree-3 spline: degree-2 spline with control 3 (P_{i+1} − P_i) / (u_{i+4} −
  // u_{i+1}) on the knot vector without its end knots.
  const int k = span_of(t);
  double d[3];
  for (int j = 0; j < 3; ++j) {
    const int i = k - 3 + j;
    const double den = knots_[i + 4] - knots_[i + 1];
    d[j] = den > 0 ? 3 * (control_[i + 1] - control_[i]) / den : 0.0;
  }
  for (int r = 1; r <= 2; ++r) {
    for (int j = 2; j >= r; --j) {
      const int i = k - 3 + j;  // Q index; the reduced knot vector is knots_ shifted by one
      const double den = knots_[i + 1 + 3 - r] - knots_[i + 1];
      const double a = den > 0 ? (t - knots_[i + 1]) / den : 0.0;
      d[j] = (1 - a) * d[j - 1] + a * d[j];
    }
  }
  return d[2];
}

double bspline_basis(std::span<const double> u, int i, int p, double t) {
  if (p == 0) {
    const bool last = t == u.back() && u[i] < u[i + 1] && u[i + 1] == u.back();
    return (u[i] <= t && t < u[i + 1]) || last ? 1.0 : 0.0;
  }
  double v = 0;
  const double d1 = u[i + p] - u[i], d2 = u[i + p + 1] - u[i + 1];
  if (d1 > 0) v += (t - u[i]) / d1 * bspline_basis(u, i, p - 1, t);
  if (d2 > 0) v += (u[i + p + 1] - t) / d2 * bspline_basis(u, i + 1, p - 1, t);
  return v;
}

}  // namespace hemline::policy
