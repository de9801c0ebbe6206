// Zhang & Suen's parallel thinning (1984; thesis 4.3.2, ref. [134]): boundary pixels are removed in
// two sub-iterations (south-east, then north-west) while end points and 8-connectivity are kept,
// until nothing changes. Each sub-iteration decides every pixel from the image before it (the
// parallel algorithm), bit-parallel: 64 pixels per machine word, the rule as logical operations
// on a row and its two neighbours, only rows whose neighbourhood changed in the last two
// sub-iterations re-evaluated. The result equals OpenCV contrib's ximgproc::thinning (ZHANGSUEN)
// pixel for pixel (bench/held_bench) and the textbook loop (tests).
#pragma once

#include "hemline/core/image.hpp"

namespace hemline::vision {

/// Thins a binary image (non-zero = set); returns 0/1. Pixels on the image border are treated as
/// having unset neighbours outside. `threads` is accepted for compatibility and ignored (one
/// thread does a 640 × 480 edge image in about a millisecond).
BinaryImage zhang_suen_thinning(const BinaryImage& image, int threads = 0);

}  // namespace hemline::vision
