// Zhang & Suen's parallel thinning (1984; thesis 4.3.2, ref. [134]): boundary pixels are removed in
// two sub-iterations (south-east, then north-west) while end points and 8-connectivity are kept,
// until nothing changes. Each sub-iteration decides every pixel from the previous image only, so
// rows are processed in parallel.
#pragma once

#include "hemline/core/image.hpp"

namespace hemline::vision {

/// Thins a binary image (non-zero = set); returns 0/1. Pixels on the image border are treated as
/// having unset neighbours outside. `threads` ≤ 0: all cores.
BinaryImage zhang_suen_thinning(const BinaryImage& image, int threads = 0);

}  // namespace hemline::vision
