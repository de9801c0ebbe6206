// Small numeric helpers of the simulator's inner loops (renderer, virtual Kinect): std::floor is a
// library call without SSE4.1 (the default x86-64 target) and dominated those loops.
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

}  // namespace hemline::sim::detail
