// Hashes for seeding and counter-based randomness.
#pragma once

#include <cstdint>
#include <string_view>

namespace hemline {

/// SplitMix64 (Steele, Lea & Flood 2014): a 64-bit mixing hash — per-session seeds of the policy
/// study, the counter-based noise of the virtual Kinect, per-frame seeds of recordings.
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// FNV-1a (64 bit) of a text: stable fingerprints (the policy study's variant keys, recordings'
/// scene and script files).
inline std::uint64_t fnv1a(std::string_view s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

}  // namespace hemline
