// Internal: per-step wall-clock times of the detectors (milliseconds since a time point).
#pragma once

#include <chrono>

namespace hemline::detect::detail {

using Clock = std::chrono::steady_clock;

inline double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

}  // namespace hemline::detect::detail
