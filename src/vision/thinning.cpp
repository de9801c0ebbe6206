#include "hemline/vision/thinning.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace hemline::vision {
namespace {

using Word = std::uint64_t;

// Bits set where at least two of the eight inputs are set, bit-sliced over 64 pixels.
Word at_least_two(const Word (&p)[8]) {
  Word one = 0, two = 0;
  for (const Word x : p) {
    two |= one & x;
    one |= x;
  }
  return two;
}

// Bits set where exactly one of the eight inputs is set.
Word exactly_one(const Word (&t)[8]) {
  Word one = 0, two = 0;
  for (const Word x : t) {
    two |= one & x;
    one |= x;
  }
  return one & ~two;
}

}  // namespace

// Bit-parallel Zhang–Suen: 64 pixels per machine word, the rule of every pixel of a row in a
// few dozen logical operations on the row and its two neighbours. Pixel u of a row is bit u + 1
// of its words (bit 0 and the bits past the width are a frame of zeros), with a zero row above
// and below the image. A sub-iteration decides every pixel from the image before it (the
// parallel algorithm) and then deletes; a row is evaluated only if it or a neighbouring row
// changed in the last two sub-iterations (otherwise its pixels were tested on the same
// neighbourhood in the previous sub-iteration of the same kind and stayed).
BinaryImage zhang_suen_thinning(const BinaryImage& image, int /*threads*/) {
  const int W = image.width(), H = image.height();
  const int nw = (W + 2 + 63) / 64;  // words per row
  const int rows = H + 2;
  std::vector<Word> a(static_cast<std::size_t>(rows) * nw, 0);
  auto row = [&](int y) { return a.data() + static_cast<std::size_t>(y) * nw; };
  for (int v = 0; v < H; ++v) {
    Word* r = row(v + 1);
    const std::uint8_t* in = image.data() + static_cast<std::size_t>(v) * W;
    for (int u = 0; u < W; ++u)
      if (in[u]) r[(u + 1) >> 6] |= Word{1} << ((u + 1) & 63);
  }
  // changed[y]: the last sub-iteration that deleted a pixel of row y (−3: never).
  std::vector<int> changed(static_cast<std::size_t>(rows), -3);
  std::vector<Word> del(static_cast<std::size_t>(rows) * nw, 0);
  std::vector<char> deleting(static_cast<std::size_t>(rows), 0);
  int quiet = 0;  // consecutive sub-iterations without a deletion
  for (int sub = 0; quiet < 2; ++sub) {
    const int pass = sub % 2;
    bool any = false;
    for (int y = 1; y <= H; ++y) {
      deleting[static_cast<std::size_t>(y)] = 0;
      const int last =
          std::max({changed[static_cast<std::size_t>(y - 1)], changed[static_cast<std::size_t>(y)],
                    changed[static_cast<std::size_t>(y + 1)]});
      if (sub >= 2 && last < sub - 2) continue;
      const Word *N = row(y - 1), *C = row(y), *S = row(y + 1);
      Word* D = del.data() + static_cast<std::size_t>(y) * nw;
      bool row_any = false;
      for (int i = 0; i < nw; ++i) {
        const Word c = C[i];
        if (!c) {
          D[i] = 0;
          continue;
        }
        // The neighbour at u + 1 (east) of bit b is bit b + 1: shift right, carrying in the next
        // word's low bit; at u − 1 (west): shift left, carrying the previous word's high bit.
        auto east = [&](const Word* r) { return (r[i] >> 1) | (i + 1 < nw ? r[i + 1] << 63 : 0); };
        auto west = [&](const Word* r) { return (r[i] << 1) | (i > 0 ? r[i - 1] >> 63 : 0); };
        const Word p2 = N[i], p3 = east(N), p4 = east(C), p5 = east(S), p6 = S[i], p7 = west(S),
                   p8 = west(C), p9 = west(N);
        const Word p[8] = {p2, p3, p4, p5, p6, p7, p8, p9};
        const Word q[8] = {~p2, ~p3, ~p4, ~p5, ~p6, ~p7, ~p8, ~p9};
        // B = number of set neighbours in [2, 6]: at least two set and at least two unset.
        const Word b26 = at_least_two(p) & at_least_two(q);
        // A = number of 01 patterns in p2, p3, …, p9, p2 equal to 1.
        const Word t[8] = {q[0] & p3, q[1] & p4, q[2] & p5, q[3] & p6,
                           q[4] & p7, q[5] & p8, q[6] & p9, q[7] & p2};
        const Word a1 = exactly_one(t);
        const Word cond =
            pass == 0 ? ~(p2 & p4 & p6) & ~(p4 & p6 & p8) : ~(p2 & p4 & p8) & ~(p2 & p6 & p8);
        D[i] = c & b26 & a1 & cond;
        row_any = row_any || D[i] != 0;
      }
      deleting[static_cast<std::size_t>(y)] = row_any ? 1 : 0;
      any = any || row_any;
    }
    for (int y = 1; y <= H; ++y) {
      if (!deleting[static_cast<std::size_t>(y)]) continue;
      Word* C = row(y);
      const Word* D = del.data() + static_cast<std::size_t>(y) * nw;
      for (int i = 0; i < nw; ++i) C[i] &= ~D[i];
      changed[static_cast<std::size_t>(y)] = sub;
    }
    quiet = any ? 0 : quiet + 1;
  }
  BinaryImage out(W, H, 0);
  for (int v = 0; v < H; ++v) {
    const Word* r = row(v + 1);
    std::uint8_t* o = out.data() + static_cast<std::size_t>(v) * W;
    for (int u = 0; u < W; ++u) o[u] = (r[(u + 1) >> 6] >> ((u + 1) & 63)) & 1;
  }
  return out;
}

}  // namespace hemline::vision
