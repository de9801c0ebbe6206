// Small numeric helpers of the simulator's inner loops (renderer, virtual Kinect): std::floor is a
// library call without SSE4.1 (the default x86-64 target) and dominated those loops; one hash.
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

/// SplitMix64 (Steele, Lea & Flood 2014): a 64-bit mixing hash, the counter-based random source
/// of the virtual Kinect and the per-frame seeds of recordings.
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace hemline::sim::detail
