// Closed polylines in any dimension: uniform resampling along the arc length (used by the ABCMs,
// the corner detector's outlines and the detectors' boundary models).
#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "hemline/core/error.hpp"

namespace hemline {

/// Points `spacing` apart along the closed polyline c (last point joins the first), starting at
/// c[0]; max(min_points, round(length / spacing)) of them, so the spacing is met to within
/// rounding. @throws InvalidArgument naming `who` for fewer than 3 points, non-finite points,
/// spacing ≤ 0 or a zero-length curve.
template <class V>
std::vector<V> resample_closed_polyline(std::span<const V> c, double spacing, int min_points,
                                        const char* who) {
  require(std::isfinite(spacing) && spacing > 0, who, ": spacing = ", spacing,
          " must be finite and > 0");
  require(c.size() >= 3, who, ": a closed curve needs at least 3 points, got ", c.size());
  for (std::size_t i = 0; i < c.size(); ++i)
    require(c[i].allFinite(), who, ": curve point ", i, " is not finite");
  const std::size_t m = c.size();
  double length = 0;
  for (std::size_t i = 0; i < m; ++i) length += (c[(i + 1) % m] - c[i]).norm();
  require(length > 0, who, ": the curve has zero length");
  const int n = std::max(min_points, static_cast<int>(std::lround(length / spacing)));
  std::vector<V> out;
  out.reserve(n);
  std::size_t seg = 0;
  double seg_start = 0;
  for (int k = 0; k < n; ++k) {
    const double s = length * k / n;
    for (;;) {
      const double len = (c[(seg + 1) % m] - c[seg]).norm();
      if (s <= seg_start + len || seg + 1 >= m) {
        const double t = len > 0 ? std::clamp((s - seg_start) / len, 0.0, 1.0) : 0.0;
        out.push_back(c[seg] + t * (c[(seg + 1) % m] - c[seg]));
        break;
      }
      seg_start += len;
      ++seg;
    }
  }
  return out;
}

}  // namespace hemline
