#include "hemline/detect/turning.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hemline/core/error.hpp"

namespace hemline::detect {
namespace {

constexpr double kTwoPi = 6.283185307179586;

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

}  // namespace

double wrap_arc(double s) {
  const double r = s - std::floor(s);
  return r >= 1.0 ? 0.0 : r;
}

double signed_area(const Polygon2& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) a += cross(p[i], p[(i + 1) % p.size()]);
  return 0.5 * a;
}

double perimeter(const Polygon2& p) {
  double l = 0;
  for (std::size_t i = 0; i < p.size(); ++i) l += (p[(i + 1) % p.size()] - p[i]).norm();
  return l;
}

double TurningFunction::operator()(double s) const {
  const double k = std::floor(s);
  double r = s - k;
  if (r >= 1.0) r = 0.0;
  const auto it = std::upper_bound(start.begin(), start.end(), r);
  const std::size_t i = static_cast<std::size_t>(it - start.begin()) - 1;
  return angle[i] + kTwoPi * k;
}

TurningFunction turning_function(const Polygon2& polygon) {
  for (std::size_t i = 0; i < polygon.size(); ++i)
    require(polygon[i].allFinite(), "turning_function: vertex ", i, " is not finite");
  // Distinct consecutive vertices, counterclockwise from vertex 0.
  Polygon2 p;
  const double scale = std::max(1e-300, perimeter(polygon));
  for (const auto& v : polygon)
    if (p.empty() || (v - p.back()).norm() > 1e-12 * scale) p.push_back(v);
  while (p.size() > 1 && (p.back() - p.front()).norm() <= 1e-12 * scale) p.pop_back();
  require(p.size() >= 3, "turning_function: need at least 3 distinct vertices, got ", p.size());
  const double area = signed_area(p);
  const double len = perimeter(p);
  require(std::abs(area) > 1e-9 * len * len, "turning_function: polygon has (near) zero area");
  if (area < 0) std::reverse(p.begin() + 1, p.end());
  const std::size_t n = p.size();
  TurningFunction f;
  double s = 0, theta = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e = p[(i + 1) % n] - p[i];
    if (i == 0) {
      theta = std::atan2(e.y(), e.x());
    } else {
      const Eigen::Vector2d prev = p[i] - p[i - 1];
      theta += std::atan2(cross(prev, e), prev.dot(e));
    }
    f.start.push_back(s / len);
    f.angle.push_back(theta);
    s += e.norm();
  }
  // Closing turn back to edge 0: a simple counterclockwise polygon turns by exactly 2π.
  const Eigen::Vector2d last = p[0] - p[n - 1], first = p[1] - p[0];
  const double total = theta + std::atan2(cross(last, first), last.dot(first)) - f.angle[0];
  require(std::abs(total - kTwoPi) < 1e-6, "turning_function: the polygon turns by ",
          total / kTwoPi, " full turns, not 1 (it intersects itself)");
  return f;
}

TurningMatch turning_distance_at(const TurningFunction& x, const TurningFunction& y, double u) {
  require(x.size() >= 3 && y.size() >= 3 && std::isfinite(u),
          "turning_distance_at: need two turning functions and a finite shift");
  u = wrap_arc(u);
  // Breakpoints in [0, 1): Y's steps and X's steps moved back by u.
  thread_local std::vector<double> cuts;
  cuts.clear();
  cuts.insert(cuts.end(), y.start.begin(), y.start.end());
  for (double s : x.start) cuts.push_back(wrap_arc(s - u));
  cuts.push_back(1.0);
  std::sort(cuts.begin(), cuts.end());
  double sum = 0, sum2 = 0;
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const double a = cuts[k], b = cuts[k + 1];
    if (b <= a) continue;
    const double m = 0.5 * (a + b);
    const double f = x(m + u) - y(m);
    sum += f * (b - a);
    sum2 += f * f * (b - a);
  }
  TurningMatch r;
  r.shift = u;
  r.rotation = -sum;
  r.distance = std::sqrt(std::max(0.0, sum2 - sum * sum));  // ≥ 0 up to rounding
  return r;
}

TurningMatch match_turning(const TurningFunction& x, const TurningFunction& y) {
  TurningMatch best;
  best.distance = std::numeric_limits<double>::infinity();
  for (double sx : x.start)
    for (double sy : y.start) {
      const TurningMatch m = turning_distance_at(x, y, sx - sy);
      if (m.distance < best.distance) best = m;
    }
  return best;
}

TurningMatch match_turning_grid(const TurningFunction& x, const TurningFunction& y, int shifts) {
  require(shifts >= 1, "match_turning_grid: shifts = ", shifts, " must be >= 1");
  TurningMatch best;
  best.distance = std::numeric_limits<double>::infinity();
  for (int k = 0; k < shifts; ++k) {
    const TurningMatch m = turning_distance_at(x, y, static_cast<double>(k) / shifts);
    if (m.distance < best.distance) best = m;
  }
  return best;
}

}  // namespace hemline::detect
