// Turning functions of polygons and their rotation- and start-invariant L2 distance (thesis 4.2.2,
// eqs. 4.7–4.8; Arkin et al. 1991, thesis ref. [130]).
//
// A polygon's turning function θ(s) is the counterclockwise tangent angle as a function of arc
// length s ∈ [0, 1) (perimeter scaled to 1), measured from the x-axis, with θ(s + 1) = θ(s) + 2π.
// It is a step function: edge i covers [s_i, s_{i+1}) at angle θ_i.
//
// match_turning(X, Y) minimises  ∫₀¹ (θ_X(s + u) − θ_Y(s) + φ)² ds  over the reference shift u
// and the rotation φ exactly: for fixed u the best φ is minus the mean difference, and the
// remaining function of u is concave between the m·n shifts where a step of X meets a step of Y
// (Arkin et al., Lemma 3), so its minimum is at one of them. The cost is O(m n (m + n)).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace hemline::detect {

using Polygon2 = std::vector<Eigen::Vector2d>;

/// s mod 1 in [0, 1): an arc position on a polygon of unit perimeter.
double wrap_arc(double s);

/// Signed area (> 0 for counterclockwise vertex order).
double signed_area(const Polygon2& polygon);
/// Perimeter of the closed polygon.
double perimeter(const Polygon2& polygon);

struct TurningFunction {
  std::vector<double> start;  ///< s_i: arc length (perimeter 1) where edge i begins; start[0] = 0
  std::vector<double> angle;  ///< θ_i: tangent angle of edge i (radians, cumulative turning)
  /// θ(s) for any real s (θ(s + 1) = θ(s) + 2π).
  double operator()(double s) const;
  std::size_t size() const { return start.size(); }
};

/// The turning function of a closed polygon traversed counterclockwise from vertex 0 (a clockwise
/// polygon is traversed in reverse order from vertex 0). Repeated vertices are skipped.
/// @throws InvalidArgument for fewer than 3 distinct vertices, non-finite coordinates or a
///   (near-)zero area.
TurningFunction turning_function(const Polygon2& polygon);

struct TurningMatch {
  double distance = 0.0;  ///< m(X, Y) of eq. 4.8
  double shift = 0.0;     ///< u ∈ [0, 1): Y's s = 0 corresponds to X's s = u
  double rotation = 0.0;  ///< φ: θ_X(s + u) + φ ≈ θ_Y(s), i.e. X rotated by φ matches Y
};

/// The distance for one shift u, minimised over φ (exact, O(m + n)).
TurningMatch turning_distance_at(const TurningFunction& x, const TurningFunction& y, double u);
/// Exact minimum over u and φ (eq. 4.8).
TurningMatch match_turning(const TurningFunction& x, const TurningFunction& y);
/// Reference: evaluates turning_distance_at on a uniform grid of `shifts` values of u and refines
/// nothing (an upper bound of the exact minimum, converging to it as the grid gets finer).
TurningMatch match_turning_grid(const TurningFunction& x, const TurningFunction& y, int shifts);

}  // namespace hemline::detect
