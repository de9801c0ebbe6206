// Hashes for seeding and counter-based randomness.
#pragma once

#include <cstdint>

namespace hemline {

/// SplitMix64 (Steele, Lea & Flood 2014): a 64-bit mixing hash — per-session seeds of the policy
/// study, the counter-based noise of the virtual Kinect, per-frame seeds of recordings.
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace hemline
