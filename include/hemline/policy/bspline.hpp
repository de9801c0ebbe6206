// Non-periodic uniform cubic B-splines (thesis 6.2.3): the policy φ = B(θ) from the back pole
// (θ = 0) to the front pole (θ = π) of the head ellipsoid, fully specified by N ≥ 4 one-dimensional
// control points. "Non-periodic" is the clamped (open) uniform knot vector
// (t0, t0, t0, t0, interior knots evenly spaced, t1, t1, t1, t1): the curve starts at the first and
// ends at the last control point, lies in the convex hull of the control points, and has N − 3
// polynomial pieces (it can represent N − 2 changes of direction).
#pragma once

#include <span>
#include <vector>

namespace hemline::policy {

class UniformBSpline {
 public:
  /// @throws InvalidArgument if fewer than 4 control points, a non-finite one, or t1 ≤ t0.
  UniformBSpline(std::span<const double> control, double t0, double t1);

  /// B(t) for t in [t0, t1] (de Boor's algorithm).
  /// @throws InvalidArgument if t is outside [t0, t1] or not finite.
  double operator()(double t) const;
  /// dB/dt.
  double derivative(double t) const;

  int size() const { return static_cast<int>(control_.size()); }
  const std::vector<double>& knots() const { return knots_; }
  const std::vector<double>& control() const { return control_; }
  double t0() const { return t0_; }
  double t1() const { return t1_; }

 private:
  int span_of(double t) const;
  std::vector<double> control_, knots_;
  double t0_, t1_;
};

/// Cox–de Boor basis function N_{i,p}(t) on a knot vector (the reference the tests check de Boor
/// against; right-closed at the last knot).
double bspline_basis(std::span<const double> knots, int i, int p, double t);

}  // namespace hemline::policy
