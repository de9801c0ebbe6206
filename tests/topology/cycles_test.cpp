// All simple cycles (Hanser et al. path-graph reduction) against known counts and a brute-force
// enumeration; the skeleton multigraph of thinned drawings.
#include "hemline/topology/cycles.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>

#include "hemline/core/error.hpp"
#include "hemline/topology/skeleton_graph.hpp"
#include "hemline/vision/thinning.hpp"
#include "test_util.hpp"

using namespace hemline;
using namespace hemline::topology;

namespace {

std::vector<MultigraphEdge> complete(int n) {
  std::vector<MultigraphEdge> e;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) e.push_back({a, b});
  return e;
}

std::set<std::vector<int>> sorted_sets(const std::vector<std::vector<int>>& cycles) {
  std::set<std::vector<int>> s;
  for (auto c : cycles) {
    std::sort(c.begin(), c.end());
    s.insert(c);
  }
  return s;
}

// Every reported cycle is a closed walk using each of its edges once and each vertex once.
void expect_simple(const std::vector<std::vector<int>>& cycles,
                   const std::vector<MultigraphEdge>& edges) {
  for (const auto& c : cycles) {
    std::set<int> es(c.begin(), c.end());
    EXPECT_EQ(es.size(), c.size());
    std::map<int, int> deg;
    for (int e : c) ++deg[edges[e].a], ++deg[edges[e].b];
    for (const auto& [v, d] : deg) EXPECT_EQ(d, 2) << "vertex " << v;
  }
}

}  // namespace

TEST(SimpleCycles, KnownCounts) {
  EXPECT_EQ(simple_cycles(4, complete(4)).cycles.size(), 7U);    // K4
  EXPECT_EQ(simple_cycles(5, complete(5)).cycles.size(), 37U);   // K5
  EXPECT_EQ(simple_cycles(6, complete(6)).cycles.size(), 197U);  // K6
  // Theta: two vertices, three parallel edges → 3 cycles; plus a loop → 4.
  EXPECT_EQ(simple_cycles(2, {{0, 1}, {0, 1}, {1, 0}}).cycles.size(), 3U);
  EXPECT_EQ(simple_cycles(2, {{0, 1}, {0, 1}, {1, 0}, {1, 1}}).cycles.size(), 4U);
  EXPECT_EQ(simple_cycles(7, complete(7)).cycles.size(), 1172U);  // K7
  // Wheels W_n (hub + n rim vertices): n² − n + 1 cycles.
  for (int n = 3; n <= 9; ++n) {
    std::vector<MultigraphEdge> w;
    for (int i = 0; i < n; ++i) w.push_back({0, 1 + i}), w.push_back({1 + i, 1 + (i + 1) % n});
    EXPECT_EQ(simple_cycles(n + 1, w).cycles.size(), static_cast<std::size_t>(n * n - n + 1))
        << "W_" << n;
  }
  // Grid graphs of k × k vertices: 1, 13, 213, 9349 cycles (OEIS A140517).
  const std::size_t grid_counts[] = {1, 13, 213, 9349};
  for (int k = 2; k <= 5; ++k) {
    std::vector<MultigraphEdge> g;
    for (int r = 0; r < k; ++r)
      for (int c = 0; c < k; ++c) {
        if (c + 1 < k) g.push_back({r * k + c, r * k + c + 1});
        if (r + 1 < k) g.push_back({r * k + c, (r + 1) * k + c});
      }
    EXPECT_EQ(simple_cycles(k * k, g).cycles.size(), grid_counts[k - 2]) << k << " x " << k;
  }
  // A tree has none.
  EXPECT_TRUE(simple_cycles(4, {{0, 1}, {1, 2}, {1, 3}}).cycles.empty());
  EXPECT_INVALID(simple_cycles(2, {{0, 2}}), "outside [0, 2)");
}

TEST(SimpleCycles, EqualBruteForceOnRandomMultigraphs) {
  std::mt19937 rng(17);
  std::size_t total = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 2 + trial % 7;
    std::uniform_int_distribution<int> V(0, n - 1);
    std::vector<MultigraphEdge> edges;
    const int m = n + trial % 6;
    for (int i = 0; i < m; ++i) edges.push_back({V(rng), V(rng)});  // loops and multi-edges
    const CycleSearch s = simple_cycles(n, edges);
    EXPECT_TRUE(s.complete);
    expect_simple(s.cycles, edges);
    const auto brute = simple_cycles_brute_force(n, edges);
    EXPECT_EQ(sorted_sets(s.cycles), std::set<std::vector<int>>(brute.begin(), brute.end()))
        << "trial " << trial;
    EXPECT_EQ(s.cycles.size(), brute.size()) << "trial " << trial << " (duplicates?)";
    total += brute.size();
  }
  EXPECT_GT(total, 300U);  // the graphs are not trivially acyclic
}

TEST(SimpleCycles, LimitsStopTheSearchAndSaySo) {
  CycleLimits l;
  l.max_cycles = 10;
  const CycleSearch s = simple_cycles(7, complete(7), l);
  EXPECT_FALSE(s.complete);
  EXPECT_EQ(s.cycles.size(), 10U);
}

namespace {

BinaryImage draw(int w, int h, const std::vector<std::array<int, 4>>& rects, int thickness) {
  BinaryImage im(w, h, 0);
  for (const auto& r : rects)  // rectangle outlines (x0, y0, x1, y1), `thickness` px wide
    for (int v = r[1]; v <= r[3]; ++v)
      for (int u = r[0]; u <= r[2]; ++u)
        if (u < r[0] + thickness || u > r[2] - thickness || v < r[1] + thickness ||
            v > r[3] - thickness)
          im(u, v) = 1;
  return im;
}

}  // namespace

// Textbook Zhang–Suen over the whole image every sub-iteration (the oracle).
BinaryImage reference_thinning(const BinaryImage& in) {
  BinaryImage a = in;
  const int W = a.width(), H = a.height();
  auto at = [&](const BinaryImage& im, int u, int v) {
    return u >= 0 && v >= 0 && u < W && v < H && im(u, v) ? 1 : 0;
  };
  for (bool changed = true; changed;) {
    changed = false;
    for (int pass = 0; pass < 2; ++pass) {
      BinaryImage b = a;
      for (int v = 0; v < H; ++v)
        for (int u = 0; u < W; ++u) {
          if (!a(u, v)) continue;
          const int p[8] = {at(a, u, v - 1),     at(a, u + 1, v - 1), at(a, u + 1, v),
                            at(a, u + 1, v + 1), at(a, u, v + 1),     at(a, u - 1, v + 1),
                            at(a, u - 1, v),     at(a, u - 1, v - 1)};
          int B = 0, A = 0;
          for (int k = 0; k < 8; ++k) B += p[k], A += !p[k] && p[(k + 1) % 8];
          const bool c = pass == 0 ? (p[0] * p[2] * p[4] == 0 && p[2] * p[4] * p[6] == 0)
                                   : (p[0] * p[2] * p[6] == 0 && p[0] * p[4] * p[6] == 0);
          if (B >= 2 && B <= 6 && A == 1 && c) b(u, v) = 0, changed = true;
        }
      a = b;
    }
  }
  return a;
}

TEST(ZhangSuen, EqualsTheTextbookAlgorithmOnRandomBlobs) {
  std::mt19937 rng(23);
  for (int trial = 0; trial < 8; ++trial) {
    BinaryImage im(90, 70, 0);
    std::uniform_int_distribution<int> U(0, 89), V(0, 69), R(2, 9);
    for (int k = 0; k < 12; ++k) {
      const int cu = U(rng), cv = V(rng), r = R(rng);
      for (int v = 0; v < 70; ++v)
        for (int u = 0; u < 90; ++u)
          if ((u - cu) * (u - cu) + (v - cv) * (v - cv) <= r * r) im(u, v) = 1;
    }
    EXPECT_EQ(vision::zhang_suen_thinning(im, 2).pixels(), reference_thinning(im).pixels())
        << "trial " << trial;
  }
}

TEST(ZhangSuen, EqualsTheTextbookAlgorithmAcrossWordBoundaries) {
  // Widths around multiples of 64 (the bit-parallel rows' words) and blobs cut by the border.
  std::mt19937 rng(29);
  for (int w : {1, 2, 61, 62, 63, 64, 65, 126, 127, 128, 129, 200}) {
    BinaryImage im(w, 40, 0);
    std::uniform_int_distribution<int> U(-3, w + 2), V(-3, 42), R(1, 8);
    for (int k = 0; k < 2 + w / 10; ++k) {
      const int cu = U(rng), cv = V(rng), r = R(rng);
      for (int v = 0; v < 40; ++v)
        for (int u = 0; u < w; ++u)
          if ((u - cu) * (u - cu) + (v - cv) * (v - cv) <= r * r) im(u, v) = 1;
    }
    if (w >= 4)
      for (int v = 0; v < 40; ++v) im(w - 1, v) = im(w - 2, v) = 1;  // a bar on the right border
    EXPECT_EQ(vision::zhang_suen_thinning(im).pixels(), reference_thinning(im).pixels())
        << "width " << w;
  }
  EXPECT_TRUE(vision::zhang_suen_thinning(BinaryImage(0, 0, 0)).pixels().empty());
}

TEST(ZhangSuen, ThinsToOnePixelKeepingTopology) {
  // A 5 px thick ring thins to a closed curve with the same hole; a thick bar to a line.
  const BinaryImage ring = draw(80, 60, {{10, 10, 70, 50}}, 5);
  const BinaryImage t = vision::zhang_suen_thinning(ring, 2);
  int set = 0, thick = 0;
  for (int v = 0; v + 1 < 60; ++v)
    for (int u = 0; u + 1 < 80; ++u) {
      set += t(u, v);
      EXPECT_LE(t(u, v), ring(u, v));  // only removes
      thick += t(u, v) && t(u + 1, v) && t(u, v + 1) && t(u + 1, v + 1);
    }
  EXPECT_EQ(thick, 0) << "no 2 x 2 block left";
  EXPECT_GT(set, 150);
  const SkeletonGraph g = skeleton_graph(t);
  ASSERT_EQ(g.edges.size(), 1U);  // one loop edge on a single vertex
  EXPECT_EQ(g.edges[0].a, g.edges[0].b);
  EXPECT_EQ(simple_cycles(static_cast<int>(g.vertices.size()), g.multigraph()).cycles.size(), 1U);
  // Same result with one thread.
  EXPECT_EQ(vision::zhang_suen_thinning(ring, 1).pixels(), t.pixels());
}

TEST(SkeletonGraph, ThetaShapeWithATailHasThreeCycles) {
  // Two rectangles sharing a side (a θ): 2 junctions, 3 branches, 3 simple cycles; a free tail
  // sticking out is dropped; a separate open curve too.
  BinaryImage im = draw(120, 80, {{10, 10, 60, 60}, {60, 10, 110, 60}}, 3);
  for (int u = 30; u < 40; ++u)
    for (int v = 61; v < 75; ++v) im(u, v) = 1;            // tail below
  for (int u = 5; u < 50; ++u) im(u, 77) = im(u, 78) = 1;  // open curve
  const BinaryImage t = vision::zhang_suen_thinning(im, 2);
  const SkeletonGraph g = skeleton_graph(t);
  const CycleSearch s = simple_cycles(static_cast<int>(g.vertices.size()), g.multigraph());
  EXPECT_EQ(s.cycles.size(), 3U);
  // The cycles' pixel lengths: two squares and the outer rectangle.
  std::vector<std::size_t> lengths;
  for (const auto& c : s.cycles) lengths.push_back(g.cycle_pixels(c).size());
  std::sort(lengths.begin(), lengths.end());
  ASSERT_EQ(lengths.size(), 3U);
  EXPECT_NEAR(static_cast<double>(lengths[0]), 4 * 48, 20);
  EXPECT_NEAR(static_cast<double>(lengths[2]), 2 * 98 + 2 * 48, 30);
}
