#include "hemline/vision/thinning.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <vector>

namespace hemline::vision {
namespace {

// Zhang–Suen's test on a neighbourhood given as its 8 values p2 … p9 (clockwise from north).
bool deletable_rule(int p2, int p3, int p4, int p5, int p6, int p7, int p8, int p9, int pass) {
  const int B = p2 + p3 + p4 + p5 + p6 + p7 + p8 + p9;
  if (B < 2 || B > 6) return false;
  const int A = (!p2 && p3) + (!p3 && p4) + (!p4 && p5) + (!p5 && p6) + (!p6 && p7) + (!p7 && p8) +
                (!p8 && p9) + (!p9 && p2);
  if (A != 1) return false;
  return pass == 0 ? (p2 * p4 * p6 == 0 && p4 * p6 * p8 == 0)
                   : (p2 * p4 * p8 == 0 && p2 * p6 * p8 == 0);
}

// The rule tabulated for both sub-iterations over the 256 neighbourhoods (bit k = p(k + 2)).
struct DeletableTable {
  std::array<std::array<std::uint8_t, 256>, 2> t{};
  DeletableTable() {
    for (int pass = 0; pass < 2; ++pass)
      for (int c = 0; c < 256; ++c)
        t[pass][c] = deletable_rule(c & 1, c >> 1 & 1, c >> 2 & 1, c >> 3 & 1, c >> 4 & 1,
                                    c >> 5 & 1, c >> 6 & 1, c >> 7 & 1, pass);
  }
};

// Zhang–Suen's test for one pixel of a framed image (a one-pixel frame of zeros).
bool deletable(const std::uint8_t* a, std::size_t i, int pw, int pass) {
  static const DeletableTable table;
  const int code = a[i - pw] | a[i - pw + 1] << 1 | a[i + 1] << 2 | a[i + pw + 1] << 3 |
                   a[i + pw] << 4 | a[i + pw - 1] << 5 | a[i - 1] << 6 | a[i - pw - 1] << 7;
  return table.t[pass][code] != 0;
}

}  // namespace

BinaryImage zhang_suen_thinning(const BinaryImage& image, int threads) {
  const int W = image.width(), H = image.height();
  const int nt = threads > 0 ? threads : std::max(1, omp_get_max_threads());
  const int pw = W + 2;
  std::vector<std::uint8_t> a(static_cast<std::size_t>(pw) * (H + 2), 0);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) a[static_cast<std::size_t>(v + 1) * pw + u + 1] = image(u, v) != 0;
  const std::ptrdiff_t nb[8] = {-pw - 1, -pw, -pw + 1, -1, 1, pw - 1, pw, pw + 1};
  // Only the front is examined: set pixels with an unset neighbour at first, then pixels whose
  // neighbourhood changed. A pixel that failed both sub-iterations with an unchanged
  // neighbourhood cannot pass later until a neighbour goes. Each sub-iteration decides from the
  // image as it was before it (the parallel algorithm), so the result is Zhang–Suen's.
  std::vector<std::size_t> cand, next, del;
  for (int v = 1; v <= H; ++v)
    for (int u = 1; u <= W; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * pw + u;
      if (!a[i]) continue;
      bool edge = false;
      for (std::ptrdiff_t d : nb) edge = edge || !a[i + d];
      if (edge) cand.push_back(i);
    }
  std::vector<int> touched(a.size(), -1);  // last iteration a neighbour was deleted
  std::vector<std::uint8_t> queued(a.size(), 0), flag;
  for (int iter = 0; !cand.empty(); ++iter) {
    bool any = false;
    for (int pass = 0; pass < 2; ++pass) {
      flag.assign(cand.size(), 0);
      const long n = static_cast<long>(cand.size());
#pragma omp parallel for schedule(static) num_threads(nt) if (n > 65536)
      for (long k = 0; k < n; ++k) flag[k] = a[cand[k]] && deletable(a.data(), cand[k], pw, pass);
      del.clear();
      for (long k = 0; k < n; ++k)
        if (flag[k]) del.push_back(cand[k]);
      for (std::size_t i : del) a[i] = 0;
      for (std::size_t i : del)
        for (std::ptrdiff_t d : nb) touched[i + d] = iter;
      any = any || !del.empty();
      if (pass == 0) {
        // The second sub-iteration also sees pixels that became front in the first.
        for (std::size_t i : cand) queued[i] = 1;
        for (std::size_t i : del)
          for (std::ptrdiff_t d : nb) {
            const std::size_t j = i + d;
            if (a[j] && !queued[j]) queued[j] = 1, cand.push_back(j);
          }
        for (std::size_t i : cand) queued[i] = 0;
      }
    }
    if (!any) break;
    // Next front: candidates still set whose neighbourhood changed, and set neighbours of the
    // deleted pixels (all marked `touched` this iteration).
    next.clear();
    for (std::size_t i : cand)
      for (std::ptrdiff_t d : nb) {
        const std::size_t j = i + d;
        if (a[j] && touched[j] == iter && !queued[j]) queued[j] = 1, next.push_back(j);
      }
    for (std::size_t i : cand)
      if (a[i] && touched[i] == iter && !queued[i]) queued[i] = 1, next.push_back(i);
    for (std::size_t j : next) queued[j] = 0;
    std::sort(next.begin(), next.end());
    cand.swap(next);
  }
  BinaryImage out(W, H, 0);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) out(u, v) = a[static_cast<std::size_t>(v + 1) * pw + u + 1];
  return out;
}

}  // namespace hemline::vision
