#include "hemline/vision/thinning.hpp"

#include <omp.h>

#include <algorithm>

namespace hemline::vision {

BinaryImage zhang_suen_thinning(const BinaryImage& image, int threads) {
  const int W = image.width(), H = image.height();
  const int nt = threads > 0 ? threads : std::max(1, omp_get_max_threads());
  // A one-pixel frame of zeros avoids bounds checks.
  const int PW = W + 2;
  std::vector<std::uint8_t> a(static_cast<std::size_t>(PW) * (H + 2), 0), b;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) a[(v + 1) * PW + u + 1] = image(u, v) ? 1 : 0;
  b = a;
  bool changed = true;
  while (changed) {
    changed = false;
    for (int pass = 0; pass < 2; ++pass) {
      int removed = 0;
#pragma omp parallel for schedule(static) num_threads(nt) reduction(+ : removed)
      for (int v = 1; v <= H; ++v) {
        for (int u = 1; u <= W; ++u) {
          const std::size_t i = static_cast<std::size_t>(v) * PW + u;
          b[i] = a[i];
          if (!a[i]) continue;
          // Neighbours P2 … P9 clockwise from north.
          const std::uint8_t p2 = a[i - PW], p3 = a[i - PW + 1], p4 = a[i + 1], p5 = a[i + PW + 1],
                             p6 = a[i + PW], p7 = a[i + PW - 1], p8 = a[i - 1], p9 = a[i - PW - 1];
          const int B = p2 + p3 + p4 + p5 + p6 + p7 + p8 + p9;
          if (B < 2 || B > 6) continue;
          const int A = (!p2 && p3) + (!p3 && p4) + (!p4 && p5) + (!p5 && p6) + (!p6 && p7) +
                        (!p7 && p8) + (!p8 && p9) + (!p9 && p2);
          if (A != 1) continue;
          const bool del = pass == 0 ? (p2 * p4 * p6 == 0 && p4 * p6 * p8 == 0)
                                     : (p2 * p4 * p8 == 0 && p2 * p6 * p8 == 0);
          if (del) {
            b[i] = 0;
            ++removed;
          }
        }
      }
      std::swap(a, b);
      changed = changed || removed > 0;
    }
  }
  BinaryImage out(W, H, 0);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) out(u, v) = a[(v + 1) * PW + u + 1];
  return out;
}

}  // namespace hemline::vision
