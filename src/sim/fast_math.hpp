// Small numeric helpers for the per-pixel loops of the renderer and the virtual Kinect. std::floor
// is a library call without SSE4.1 (the default x86-64 target) and dominated those loops.
#pragma once

#include <cmath>
#include <cstdint>

namespace hemline::sim::detail {

/// ⌊x⌋ for |x| < 2³¹ (callers clamp first).
inline int floor_to_int(double x) {
  const auto i = static_cast<std::int32_t>(x);
  return i - (x < i);
}

/// Nearest integer (halves up) for |x| < 2³¹.
inline int round_to_int(double x) {
  return floor_to_int(x + 0.5);
}

/// acos for x ∈ [0, 1] (Abramowitz & Stegun 4.4.45, |error| ≤ 7e-5 rad).
inline double fast_acos(double x) {
  return std::sqrt(1 - x) * (1.5707288 + x * (-0.2121144 + x * (0.0742610 - 0.0187293 * x)));
}

}  // namespace hemline::sim::detail
