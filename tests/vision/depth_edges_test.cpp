// Surface-normal depth edges on analytic depth images (steps, creases, flat planes); the
// motion-aware temporal average.
#include "hemline/vision/depth_edges.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "hemline/core/error.hpp"
#include "test_util.hpp"

using namespace hemline;
using namespace hemline::vision;

namespace {

const Camera& cam() {
  static const Camera c(Intrinsics::from_fov(160, 120, 57, 43), Pose());
  return c;
}

// A plane 1 m away with a raised 40 × 30 px block (10 cm nearer) and a roof crease at u = 120:
// the depth along a view ray for the plane tilted by ±30° about the crease line.
DepthImage scene() {
  DepthImage d(160, 120, 1.0F);
  const Intrinsics& K = cam().intrinsics();
  for (int v = 0; v < 120; ++v)
    for (int u = 0; u < 160; ++u) {
      if (u >= 30 && u < 70 && v >= 40 && v < 70) d(u, v) = 0.9F;
      if (u >= 100) {  // roof: z = 1 − tan(30°) |x − x0| along the ray
        const double x0 = (120 - K.cx) / K.fx, xr = (u - K.cx) / K.fx;
        const double t = std::tan(M_PI / 6) * (xr > x0 ? 1 : -1);
        d(u, v) =
            static_cast<float>((1 + t * x0) / (1 + t * xr));  // ray ∩ plane through the crease
      }
    }
  return d;
}

}  // namespace

TEST(DepthNormalEdges, FindsStepsAndCreasesNotPlanes) {
  DepthEdgeOptions o;
  o.median = 1;
  const BinaryImage e = depth_normal_edges(scene(), cam(), o);
  auto near_feature = [](int u, int v, int r) {
    const bool step = (std::abs(u - 30) <= r || std::abs(u - 69) <= r) && v >= 40 - r && v < 70 + r;
    const bool step2 =
        (std::abs(v - 40) <= r || std::abs(v - 69) <= r) && u >= 30 - r && u < 70 + r;
    const bool crease = std::abs(u - 120) <= r || std::abs(u - 100) <= r;
    return step || step2 || crease;
  };
  int on = 0, on_total = 0, off = 0;
  for (int v = 8; v < 112; ++v)
    for (int u = 8; u < 152; ++u) {
      if (near_feature(u, v, 1)) ++on_total, on += e(u, v);
      if (!near_feature(u, v, 8)) off += e(u, v);
    }
  EXPECT_GT(on, on_total * 0.8) << "edges along steps and the crease";
  EXPECT_EQ(off, 0) << "no edges on the planes";
  // Missing depth next to a valid pixel is an edge (silhouette); NaN pixels are not edges.
  DepthImage d = scene();
  for (int v = 0; v < 120; ++v) d(5, v) = std::nanf("");
  const BinaryImage e2 = depth_normal_edges(d, cam(), o);
  EXPECT_EQ(e2(7, 60), 1);  // its normal needs u = 5 (normal range 2)
  EXPECT_EQ(e2(5, 60), 0);
}

TEST(DepthNormalEdges, MedianRemovesSpeckle) {
  DepthImage d(160, 120, 1.0F);
  std::mt19937 rng(2);
  std::uniform_int_distribution<int> U(10, 149), V(10, 109);
  for (int k = 0; k < 40; ++k) d(U(rng), V(rng)) = 0.8F;  // isolated outliers
  int with = 0, without = 0;
  DepthEdgeOptions o;
  const BinaryImage a = depth_normal_edges(d, cam(), o);
  o.median = 1;
  const BinaryImage b = depth_normal_edges(d, cam(), o);
  for (std::size_t i = 0; i < a.size(); ++i) with += a.pixels()[i], without += b.pixels()[i];
  EXPECT_EQ(with, 0);
  EXPECT_GT(without, 100);
}

TEST(DepthNormalEdges, MedianNetworkEqualsSorting) {
  // The 3 × 3 fast path against the general one (5 × 5 windows use sorting throughout): the
  // median-filtered result feeds the normals, so compare edge images of random terrain with
  // median 3 against a reference built from a sorted 3 × 3 median.
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> U(0.9F, 1.1F);
  DepthImage d(160, 120, 1.0F);
  for (auto& x : d.pixels()) x = U(rng);
  DepthImage ref(160, 120, 1.0F);
  for (int v = 0; v < 120; ++v)
    for (int u = 0; u < 160; ++u) {
      std::vector<float> w;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du)
          if (u + du >= 0 && v + dv >= 0 && u + du < 160 && v + dv < 120)
            w.push_back(d(u + du, v + dv));
      std::nth_element(w.begin(), w.begin() + w.size() / 2, w.end());
      ref(u, v) = w[w.size() / 2];
    }
  DepthEdgeOptions o;
  const BinaryImage a = depth_normal_edges(d, cam(), o);
  o.median = 1;
  const BinaryImage b = depth_normal_edges(ref, cam(), o);
  EXPECT_EQ(a.pixels(), b.pixels());
}

namespace {

// The detector written out pixel by pixel with Eigen 3-vectors, as plainly as the thesis states
// it: the oracle of the vectorized implementation (which must equal it bit for bit).
BinaryImage reference_edges(const DepthImage& depth, const Camera& camera,
                            const DepthEdgeOptions& o) {
  const Intrinsics& K = camera.intrinsics();
  const int W = depth.width(), H = depth.height(), m = o.median / 2, r = o.normal_range,
            a = o.angle_range;
  DepthImage z(W, H, std::nanf(""));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      if (!std::isfinite(depth(u, v))) continue;
      std::vector<float> w;
      for (int dv = -m; dv <= m; ++dv)
        for (int du = -m; du <= m; ++du)
          if (depth.contains(u + du, v + dv) && std::isfinite(depth(u + du, v + dv)))
            w.push_back(depth(u + du, v + dv));
      std::nth_element(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(w.size() / 2), w.end());
      z(u, v) = w[w.size() / 2];
    }
  auto point = [&](int u, int v) {
    const float x = static_cast<float>((u - K.cx) / K.fx),
                y = static_cast<float>((v - K.cy) / K.fy);
    return Eigen::Vector3f(x * z(u, v), y * z(u, v), z(u, v));
  };
  const float f = static_cast<float>(o.jump_factor);
  // With jumps: q is on p's surface if their depths differ by at most f · z_p.
  auto same = [&](int u, int v, int uu, int vv) {
    return std::abs(z(u, v) - z(uu, vv)) <= f * z(u, v);
  };
  Image<Eigen::Vector3f> n(W, H, Eigen::Vector3f::Zero());
  for (int v = r; v < H - r; ++v)
    for (int u = r; u < W - r; ++u) {
      Eigen::Vector3f c;
      if (f == 0) {
        if (!std::isfinite(z(u, v)) || !std::isfinite(z(u - r, v)) || !std::isfinite(z(u + r, v)) ||
            !std::isfinite(z(u, v - r)) || !std::isfinite(z(u, v + r)))
          continue;
        c = (point(u + r, v) - point(u - r, v)).cross(point(u, v + r) - point(u, v - r));
      } else {
        const bool l = same(u, v, u - r, v), rr = same(u, v, u + r, v), t = same(u, v, u, v - r),
                   b = same(u, v, u, v + r);
        if (!(l || rr) || !(t || b)) continue;
        c = (point(rr ? u + r : u, v) - point(l ? u - r : u, v))
                .cross(point(u, b ? v + r : v) - point(u, t ? v - r : v));
      }
      if (c.norm() > 0) n(u, v) = c / c.norm();
    }
  BinaryImage out(W, H, 0);
  const int du8[8] = {-1, 0, 1, -1, 1, -1, 0, 1}, dv8[8] = {-1, -1, -1, 0, 0, 1, 1, 1};
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      if (!std::isfinite(z(u, v))) continue;
      bool occluding = false;
      for (int k = 0; k < 8 && f > 0; ++k)
        if (z.contains(u + du8[k], v + dv8[k]) &&
            !(z(u + du8[k], v + dv8[k]) - z(u, v) <= f * z(u, v)))
          occluding = true;
      if (occluding) {
        out(u, v) = 1;
        continue;
      }
      if (n(u, v).isZero()) {
        out(u, v) = u >= r && v >= r && u < W - r && v < H - r;
        continue;
      }
      float sum = 0;
      int cnt = 0;
      for (int k = 0; k < 8; ++k) {
        const int uu = u + a * du8[k], vv = v + a * dv8[k];
        if (!n.contains(uu, vv) || n(uu, vv).isZero() || (f > 0 && !same(u, v, uu, vv))) continue;
        sum += n(u, v).dot(n(uu, vv));
        ++cnt;
      }
      out(u, v) = cnt > 0 && sum / cnt < static_cast<float>(o.threshold);
    }
  return out;
}

}  // namespace

TEST(DepthNormalEdges, EqualsThePixelByPixelReference) {
  // Rough terrain with steps, NaN holes and NaN runs along the border, on an odd-sized image;
  // every option combination the detector's loops special-case, one and two threads.
  const Camera c(Intrinsics::from_fov(97, 73, 57, 43), Pose());
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> U(0.9F, 1.1F);
  std::uniform_int_distribution<int> Pu(0, 96), Pv(0, 72);
  DepthImage d(97, 73, 1.0F);
  for (int v = 0; v < 73; ++v)
    for (int u = 0; u < 97; ++u)
      d(u, v) = (u > 40 ? 1.2F : 1.0F) + 0.02F * std::sin(0.3F * u) * std::cos(0.2F * v) +
                (U(rng) - 1.0F) * 0.01F;
  for (int k = 0; k < 150; ++k) d(Pu(rng), Pv(rng)) = std::nanf("");
  for (int v = 0; v < 73; ++v) d(0, v) = std::nanf("");
  for (int u = 10; u < 30; ++u) d(u, 72) = std::nanf("");
  int edges = 0;
  for (int median : {1, 3, 5})
    for (int nr : {1, 2, 3})
      for (int ar : {1, 3})
        for (int threads : {1, 2})
          for (double jump : {0.0, 0.02}) {
            DepthEdgeOptions o;
            o.jump_factor = jump;
            o.median = median;
            o.normal_range = nr;
            o.angle_range = ar;
            o.threshold = 0.95;
            o.threads = threads;
            const BinaryImage want = reference_edges(d, c, o);
            const BinaryImage got = depth_normal_edges(d, c, o);
            ASSERT_EQ(got.pixels(), want.pixels())
                << "median " << median << ", normal range " << nr << ", angle range " << ar << ", "
                << threads << " threads, jump factor " << jump;
            for (auto e : got.pixels()) edges += e;
          }
  EXPECT_GT(edges, 72 * 200);  // real edge images, not empty ones
}

TEST(DepthNormalEdges, JumpsGiveOnePixelOccludingBoundariesAndKeepNarrowSlotsOpen) {
  // A board 0.9 m away with a vertical slot 8 px wide (u 76 … 83) through which a wall 1.0 m
  // away shows: like a narrow opening seen behind its rim.
  DepthImage d(160, 120, 0.9F);
  for (int v = 0; v < 120; ++v)
    for (int u = 76; u < 84; ++u) d(u, v) = 1.0F;
  DepthEdgeOptions o;
  o.normal_range = 3;
  const BinaryImage plain = depth_normal_edges(d, cam(), o);
  o.jump_factor = 0.02;
  const BinaryImage jumps = depth_normal_edges(d, cam(), o);
  const int v = 60;
  int plain_row = 0, jump_row = 0;
  for (int u = 60; u < 100; ++u) plain_row += plain(u, v), jump_row += jumps(u, v);
  // The plain detector's bands of the two jumps merge: the whole slot is edge.
  for (int u = 76; u < 84; ++u) EXPECT_EQ(plain(u, v), 1) << u;
  EXPECT_GE(plain_row, 14);
  // With jumps: exactly the board's two pixels next to the slot (the near sides), the wall
  // inside the slot is no edge.
  EXPECT_EQ(jump_row, 2);
  EXPECT_EQ(jumps(75, v), 1);
  EXPECT_EQ(jumps(84, v), 1);
  // Missing depth next to depth is an occluding boundary too; the plane has no edges.
  DepthImage h(160, 120, 1.0F);
  for (int u = 100; u < 160; ++u) h(u, 50) = std::nanf("");
  const BinaryImage e = depth_normal_edges(h, cam(), o);
  int total = 0;
  for (auto x : e.pixels()) total += x;
  EXPECT_EQ(e(110, 49), 1);
  EXPECT_EQ(e(110, 51), 1);
  EXPECT_EQ(total, 2 * 61 + 1);  // rows 49 and 51 at u 99 … 159 (diagonals count), and (99, 50)
}

TEST(DepthNormalEdges, BadInput) {
  DepthEdgeOptions o;
  o.median = 2;
  EXPECT_INVALID(depth_normal_edges(scene(), cam(), o), "median");
  EXPECT_INVALID(depth_normal_edges(DepthImage(10, 10, 1.0F), cam()), "10 x 10");
  o.median = 3;
  o.jump_factor = -0.1;
  EXPECT_INVALID(depth_normal_edges(scene(), cam(), o), "jump factor");
}

TEST(DepthAverager, AveragesStillPixelsAndRestartsMovingOnes) {
  DepthAverager avg(4, 0.01);
  std::mt19937 rng(1);
  std::normal_distribution<float> noise(0, 0.002F);
  for (int f = 0; f < 4; ++f) {
    DepthImage d(50, 1, 1.0F);
    for (auto& x : d.pixels()) x += noise(rng);
    d(0, 0) = f < 3 ? 1.0F : 1.5F;  // pixel 0 moves in the last frame
    d(1, 0) = std::nanf("");        // pixel 1 never has depth
    avg.add(d);
  }
  double s = 0;
  for (int u = 2; u < 50; ++u) s += (avg.mean()(u, 0) - 1) * (avg.mean()(u, 0) - 1);
  EXPECT_LT(std::sqrt(s / 48), 0.0016);  // ≈ 0.002 / √4
  EXPECT_FLOAT_EQ(avg.mean()(0, 0), 1.5F);
  EXPECT_TRUE(std::isnan(avg.mean()(1, 0)));
  EXPECT_INVALID(avg.add(DepthImage(3, 3, 1.0F)), "3 x 3");
  EXPECT_INVALID(DepthAverager(0, 0.01), "frames");
}
