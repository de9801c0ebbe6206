// Zhang & Suen's parallel thinning (1984; thesis 4.3.2, ref. [134]): boundary pixels are removed in
// two sub-iterations (south-east, then north-west) while end points and 8-connectivity are kept,
// until nothing changes. Each sub-iteration decides every pixel from the image before it (the
// parallel algorithm), but only the front is examined: set pixels next to unset ones at first,
// then those whose neighbourhood changed. The front is split over threads only when it exceeds
// 65536 pixels (smaller fronts cost more in thread hand-offs than they gain on this machine).
// The result equals OpenCV contrib's ximgproc::thinning (ZHANGSUEN) pixel for pixel
// (bench/held_bench).
#pragma once

#include "hemline/core/image.hpp"

namespace hemline::vision {

/// Thins a binary image (non-zero = set); returns 0/1. Pixels on the image border are treated as
/// having unset neighbours outside. `threads` ≤ 0: all cores.
BinaryImage zhang_suen_thinning(const BinaryImage& image, int threads = 0);

}  // namespace hemline::vision
