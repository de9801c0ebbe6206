#include "hemline/vision/depth_edges.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "hemline/core/error.hpp"

namespace hemline::vision {
namespace {

// Median of 9 by the classic 19-exchange network (Paeth / Devillard), branch-free.
float median9(float* p) {
  auto sort2 = [](float& a, float& b) {
    const float lo = std::min(a, b), hi = std::max(a, b);
    a = lo;
    b = hi;
  };
  sort2(p[1], p[2]), sort2(p[4], p[5]), sort2(p[7], p[8]);
  sort2(p[0], p[1]), sort2(p[3], p[4]), sort2(p[6], p[7]);
  sort2(p[1], p[2]), sort2(p[4], p[5]), sort2(p[7], p[8]);
  sort2(p[0], p[3]), sort2(p[5], p[8]), sort2(p[4], p[7]);
  sort2(p[3], p[6]), sort2(p[1], p[4]), sort2(p[2], p[5]);
  sort2(p[4], p[7]), sort2(p[4], p[2]), sort2(p[6], p[4]);
  sort2(p[4], p[2]);
  return p[4];
}

// Row kernels on raw, non-aliasing pointers, written so that the compiler vectorizes them:
// no branches (selects on float masks, divisions on both sides evaluated), no loads through
// shared state. The arithmetic and its order are those of the straightforward per-pixel
// version on Eigen 3-vectors (x + (y + z) in dot products and norms), so the result is
// bit-identical to it (tests compare with one).

// fin[u] = 1 where d[u] is finite.
void finite_row(const float* __restrict d, int W, std::uint8_t* __restrict fin) {
  constexpr float kMax = std::numeric_limits<float>::max();
  for (int u = 0; u < W; ++u) fin[u] = std::abs(d[u]) <= kMax ? 1 : 0;
}

// z[u] = the median network of the 3 × 3 window for 1 ≤ u < W − 1 (rows p0, p1, p2).
void median9_row(const float* __restrict p0, const float* __restrict p1, const float* __restrict p2,
                 int W, float* __restrict z) {
  for (int u = 1; u + 1 < W; ++u) {
    float w[9] = {p0[u - 1], p0[u],     p0[u + 1], p1[u - 1], p1[u],
                  p1[u + 1], p2[u - 1], p2[u],     p2[u + 1]};
    z[u] = median9(w);
  }
}

// The unit normal a × b (as Eigen's cross product and norm compute it) and validity 1 if
// valid > 0 and a × b ≠ 0, else zeros (a float mask and divisions on both sides of the select:
// no branch, so the callers' loops vectorize).
struct NormalSample {
  float x, y, z, ok;
};
inline NormalSample unit_normal(float ax, float ay, float az, float bx, float by, float bz,
                                float valid) {
  const float cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
  const float len = std::sqrt(cx * cx + (cy * cy + cz * cz));
  const float good = valid > 0.0F && len > 0.0F ? 1.0F : 0.0F;
  const float div = good > 0.0F ? len : 1.0F;
  const float qx = cx / div, qy = cy / div, qz = cz / div;
  return {good > 0.0F ? qx : 0.0F, good > 0.0F ? qy : 0.0F, good > 0.0F ? qz : 0.0F, good};
}

// Camera-frame unit normals of the row for r ≤ u < W − r, from the points ± r away (row zc,
// rows zt / zb r above / below; x ray factors xs, y ray factors of the three rows); the four
// planes 0 where a depth is missing.
void normals_row(const float* __restrict zc, const float* __restrict zt, const float* __restrict zb,
                 const float* __restrict xs, float yc, float yt, float yb, int r, int W,
                 float* __restrict ox, float* __restrict oy, float* __restrict oz,
                 float* __restrict ok) {
  for (int u = r; u < W - r; ++u) {
    const float zl = zc[u - r], zr = zc[u + r], zu = zt[u], zd = zb[u], xu = xs[u];
    const float ax = xs[u + r] * zr - xs[u - r] * zl, ay = yc * zr - yc * zl, az = zr - zl;
    const float bx = xu * zd - xu * zu, by = yb * zd - yt * zu, bz = zd - zu;
    const float c = zc[u];
    // NaN depths make the normal's length NaN, and NaN > 0 is false.
    const NormalSample q = unit_normal(ax, ay, az, bx, by, bz, c == c ? 1.0F : 0.0F);
    ox[u] = q.x, oy[u] = q.y, oz[u] = q.z, ok[u] = q.ok;
  }
}

// e[u] for a ≤ u < W − a: the mean cosine between the normal at u and the valid ones of the 8
// neighbours (offsets off[k] from u, all inside the image) is below thr. Invalid normals are
// zero: they add nothing to the sum and nothing to the count. (Pixels without a normal are
// decided afterwards.)
void cosine_row(const float* __restrict nx, const float* __restrict ny, const float* __restrict nz,
                const float* __restrict ok, const std::ptrdiff_t* __restrict off, int a, int W,
                float thr, std::uint8_t* __restrict e) {
  const std::ptrdiff_t o0 = off[0], o1 = off[1], o2 = off[2], o3 = off[3], o4 = off[4], o5 = off[5],
                       o6 = off[6], o7 = off[7];
  for (int u = a; u < W - a; ++u) {
    float sum = 0, cnt = 0;
    for (const std::ptrdiff_t o : {o0, o1, o2, o3, o4, o5, o6, o7}) {
      const std::ptrdiff_t j = u + o;
      sum += nx[u] * nx[j] + (ny[u] * ny[j] + nz[u] * nz[j]);
      cnt += ok[j];
    }
    const float mean = sum / (cnt > 0.0F ? cnt : 1.0F);
    e[u] = cnt > 0.0F && mean < thr ? 1 : 0;
  }
}

// The same two kernels when depth jumps split the surfaces (jump factor f > 0; scalar code —
// the compiler does not vectorize these two): a neighbour
// whose depth differs from the pixel's by more than f · z is on another surface. The normal
// then uses the one-sided difference on the pixel's side (none if both sides jump), the mean
// cosine only the neighbours on the pixel's surface, and a pixel with a farther surface (or no
// depth) among its 8 direct neighbours is an edge: the occluding boundary, one pixel wide.
void normals_row_jumps(const float* __restrict zc, const float* __restrict zt,
                       const float* __restrict zb, const float* __restrict xs, float yc, float yt,
                       float yb, int r, int W, float f, float* __restrict ox, float* __restrict oy,
                       float* __restrict oz, float* __restrict ok) {
  for (int u = r; u < W - r; ++u) {
    const float c = zc[u], zl = zc[u - r], zr = zc[u + r], zu = zt[u], zd = zb[u], xu = xs[u];
    const float lim = f * c;
    const bool lok = std::abs(c - zl) <= lim, rok = std::abs(c - zr) <= lim,
               tok = std::abs(c - zu) <= lim, bok = std::abs(c - zd) <= lim;
    const float xA = rok ? xs[u + r] : xu, zA = rok ? zr : c;  // right end (or the pixel)
    const float xB = lok ? xs[u - r] : xu, zB = lok ? zl : c;  // left end
    const float ax = xA * zA - xB * zB, ay = yc * zA - yc * zB, az = zA - zB;
    const float yD = bok ? yb : yc, zD = bok ? zd : c;  // lower end
    const float yU = tok ? yt : yc, zU = tok ? zu : c;  // upper end
    const float bx = xu * zD - xu * zU, by = yD * zD - yU * zU, bz = zD - zU;
    const NormalSample q =
        unit_normal(ax, ay, az, bx, by, bz, (lok || rok) && (tok || bok) ? 1.0F : 0.0F);
    ox[u] = q.x, oy[u] = q.y, oz[u] = q.z, ok[u] = q.ok;
  }
}

// off: the 8 neighbours a px away, off1: the 8 direct neighbours (all inside the image for
// a ≤ u < W − a on the rows the caller passes).
void cosine_row_jumps(const float* __restrict nx, const float* __restrict ny,
                      const float* __restrict nz, const float* __restrict ok,
                      const float* __restrict z, const std::ptrdiff_t* __restrict off,
                      const std::ptrdiff_t* __restrict off1, int a, int W, float thr, float f,
                      std::uint8_t* __restrict e) {
  const std::ptrdiff_t o0 = off[0], o1 = off[1], o2 = off[2], o3 = off[3], o4 = off[4], o5 = off[5],
                       o6 = off[6], o7 = off[7];
  const std::ptrdiff_t d0 = off1[0], d1 = off1[1], d2 = off1[2], d3 = off1[3], d4 = off1[4],
                       d5 = off1[5], d6 = off1[6], d7 = off1[7];
  for (int u = a; u < W - a; ++u) {
    const float c = z[u], lim = f * c;
    float sum = 0, cnt = 0;
    for (const std::ptrdiff_t o : {o0, o1, o2, o3, o4, o5, o6, o7}) {
      const std::ptrdiff_t j = u + o;
      const float w = std::abs(c - z[j]) <= lim ? ok[j] : 0.0F;
      sum += w * (nx[u] * nx[j] + (ny[u] * ny[j] + nz[u] * nz[j]));
      cnt += w;
    }
    bool occluding = false;
    for (const std::ptrdiff_t o : {d0, d1, d2, d3, d4, d5, d6, d7}) {
      const float q = z[u + o];
      occluding = occluding || !(q - c <= lim);  // farther by more than f · z, or no depth
    }
    const float mean = sum / (cnt > 0.0F ? cnt : 1.0F);
    e[u] = c == c && (occluding || (cnt > 0.0F && mean < thr)) ? 1 : 0;
  }
}

}  // namespace

void DepthEdgeOptions::validate(const std::string& who) const {
  require(median >= 1 && median % 2 == 1 && median <= 7, who, ": median size ", median,
          " must be odd, 1 … 7");
  require(normal_range >= 1 && angle_range >= 1, who, ": normal and angle ranges must be >= 1");
  require(std::isfinite(threshold) && threshold >= -1 && threshold <= 1, who, ": threshold ",
          threshold, " must be a cosine in [-1, 1]");
  require(std::isfinite(jump_factor) && jump_factor >= 0 && jump_factor < 1, who, ": jump factor ",
          jump_factor, " must lie in [0, 1)");
}

BinaryImage depth_normal_edges(const DepthImage& depth, const Camera& camera,
                               const DepthEdgeOptions& o) {
  o.validate("depth_normal_edges");
  const Intrinsics& K = camera.intrinsics();
  const int W = depth.width(), H = depth.height();
  require(W == K.width && H == K.height, "depth_normal_edges: depth is ", W, " x ", H,
          ", the camera ", K.width, " x ", K.height);
  const int nt = o.threads > 0 ? o.threads : std::max(1, omp_get_max_threads());
  // Three passes over rows (median, normals, mean cosine) with vectorized row kernels on
  // planes of floats (normals as x, y, z planes plus a validity plane); the rare cases (missing
  // depth in a median window, pixels without a normal, the image border) in scalar loops.
  const std::size_t N = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
  const float nan = std::nanf("");
  // Planes left uninitialised here: every pixel is written by the passes (in parallel).
  const std::unique_ptr<float[]> zp(new float[N]), nxp(new float[N]), nyp(new float[N]),
      nzp(new float[N]), okp(new float[N]);
  const std::unique_ptr<std::uint8_t[]> finp(new std::uint8_t[N]);
  float *z = zp.get(), *nx = nxp.get(), *ny = nyp.get(), *nz = nzp.get(), *ok = okp.get();
  std::uint8_t* fin = finp.get();
  const int m = o.median / 2, r = o.normal_range, a = o.angle_range;
  const float thr = static_cast<float>(o.threshold);
  const float* D = depth.data();
  BinaryImage out(W, H, 0);
  std::uint8_t* E = out.data();
  // Ray factors: the camera-frame point at (u, v) is (xs[u] z, ys[v] z, z).
  std::vector<float> xs(static_cast<std::size_t>(W)), ys(static_cast<std::size_t>(H));
  for (int u = 0; u < W; ++u)
    xs[static_cast<std::size_t>(u)] = static_cast<float>((u - K.cx) / K.fx);
  for (int v = 0; v < H; ++v)
    ys[static_cast<std::size_t>(v)] = static_cast<float>((v - K.cy) / K.fy);
  auto at = [W](int u, int v) {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(W) + static_cast<std::size_t>(u);
  };
  // The median of the valid values in the window (NaN if none), by sorting.
  auto median_sorted = [&](int u, int v) {
    std::array<float, 49> win{};
    int cnt = 0;
    for (int dv = -m; dv <= m; ++dv)
      for (int du = -m; du <= m; ++du) {
        const int uu = u + du, vv = v + dv;
        if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
        const float d = D[at(uu, vv)];
        if (std::isfinite(d)) win[static_cast<std::size_t>(cnt++)] = d;
      }
    std::nth_element(win.begin(), win.begin() + cnt / 2, win.begin() + cnt);
    return win[static_cast<std::size_t>(cnt / 2)];
  };
  const std::ptrdiff_t aW = static_cast<std::ptrdiff_t>(a) * W;
  const std::ptrdiff_t off[8] = {-a - aW, -aW, a - aW, -a, a, -a + aW, aW, a + aW};
  const std::ptrdiff_t off1[8] = {-1 - W, -W, 1 - W, -1, 1, -1 + W, W, 1 + W};
  const float f = static_cast<float>(o.jump_factor);
  const int du8[8] = {-1, 0, 1, -1, 1, -1, 0, 1}, dv8[8] = {-1, -1, -1, 0, 0, 1, 1, 1};
  // One parallel region (a fork/join each costs more than a pass of a small image on this kind
  // of machine); the implicit barrier after each `omp for` orders the passes.
#pragma omp parallel num_threads(nt)
  {
#pragma omp for schedule(static)
    for (int v = 0; v < H; ++v) finite_row(D + at(0, v), W, fin + at(0, v));
      // Median. 3 × 3: the exchange network on every interior pixel, then the windows with a
      // missing value (and the border) again by sorting the valid ones.
#pragma omp for schedule(static)
    for (int v = 0; v < H; ++v) {
      float* zr = z + at(0, v);
      const std::uint8_t* f1 = fin + at(0, v);
      if (m == 1 && v > 0 && v + 1 < H) {
        median9_row(D + at(0, v - 1), D + at(0, v), D + at(0, v + 1), W, zr);
        const std::uint8_t* f0 = f1 - W;
        const std::uint8_t* f2 = f1 + W;
        for (int u = 0; u < W; ++u) {
          if (!f1[u]) {
            zr[u] = nan;
            continue;
          }
          const bool all =
              u > 0 && u + 1 < W &&
              f0[u - 1] & f0[u] & f0[u + 1] & f1[u - 1] & f1[u + 1] & f2[u - 1] & f2[u] & f2[u + 1];
          if (!all) zr[u] = median_sorted(u, v);
        }
      } else {
        for (int u = 0; u < W; ++u) zr[u] = f1[u] ? median_sorted(u, v) : nan;
      }
    }
#pragma omp for schedule(static)
    for (int v = 0; v < H; ++v) {
      const std::size_t row = at(0, v);
      const bool inner = v >= r && v < H - r;
      for (float* p : {nx, ny, nz, ok}) {  // no normal within r of the border
        if (!inner) {
          std::fill(p + row, p + row + W, 0.0F);
          continue;
        }
        std::fill(p + row, p + row + std::min(r, W), 0.0F);
        std::fill(p + row + std::max(0, W - r), p + row + W, 0.0F);
      }
      if (!inner) continue;
      const float *zt = z + at(0, v - r), *zb = z + at(0, v + r);
      const float yc = ys[static_cast<std::size_t>(v)], yt = ys[static_cast<std::size_t>(v - r)],
                  yb = ys[static_cast<std::size_t>(v + r)];
      if (f > 0)
        normals_row_jumps(z + row, zt, zb, xs.data(), yc, yt, yb, r, W, f, nx + row, ny + row,
                          nz + row, ok + row);
      else
        normals_row(z + row, zt, zb, xs.data(), yc, yt, yb, r, W, nx + row, ny + row, nz + row,
                    ok + row);
    }
    // One pixel decided on its own, with only the neighbours inside the image: the border,
    // and the pixels without a normal.
    auto pixel_edge = [&](int u, int v) -> std::uint8_t {
      const std::size_t i = at(u, v);
      const float c = z[i], lim = f * c;
      if (!(c == c)) return 0;
      if (f > 0)
        for (int k = 0; k < 8; ++k) {
          const int uu = u + du8[k], vv = v + dv8[k];
          if (uu >= 0 && vv >= 0 && uu < W && vv < H && !(z[at(uu, vv)] - c <= lim)) return 1;
        }
      // No normal but depth: a neighbour without depth (or, with jumps, on other surfaces on
      // both sides), the silhouette; within r of the image border: unknown.
      if (ok[i] == 0.0F) return u >= r && v >= r && u < W - r && v < H - r ? 1 : 0;
      float sum = 0, cnt = 0;
      for (int k = 0; k < 8; ++k) {
        const int uu = u + a * du8[k], vv = v + a * dv8[k];
        if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
        const std::size_t j = at(uu, vv);
        if (ok[j] == 0.0F || (f > 0 && !(std::abs(c - z[j]) <= lim))) continue;
        sum += nx[i] * nx[j] + (ny[i] * ny[j] + nz[i] * nz[j]);
        cnt += 1;
      }
      return cnt > 0 && sum / cnt < thr ? 1 : 0;
    };
#pragma omp for schedule(static)
    for (int v = 0; v < H; ++v) {
      const std::size_t row = at(0, v);
      const bool inner = v >= a && v < H - a;
      if (inner) {
        if (f > 0)
          cosine_row_jumps(nx + row, ny + row, nz + row, ok + row, z + row, off, off1, a, W, thr, f,
                           E + row);
        else
          cosine_row(nx + row, ny + row, nz + row, ok + row, off, a, W, thr, E + row);
        for (int u = a; u < W - a; ++u)
          if (ok[row + static_cast<std::size_t>(u)] == 0.0F) E[row + u] = pixel_edge(u, v);
      }
      for (int u = 0; u < W; ++u)
        if (!inner || u < a || u >= W - a) E[row + static_cast<std::size_t>(u)] = pixel_edge(u, v);
    }
  }
  return out;
}

DepthAverager::DepthAverager(int frames, double motion_m) : frames_(frames), motion_(motion_m) {
  require(frames >= 1 && frames < 65535, "DepthAverager: frames ", frames, " must be >= 1");
  require(std::isfinite(motion_m) && motion_m > 0, "DepthAverager: motion threshold ", motion_m,
          " must be > 0");
}

void DepthAverager::reset() {
  mean_ = DepthImage();
  count_ = Image<std::uint16_t>();
}

void DepthAverager::add(const DepthImage& d) {
  if (mean_.size() == 0) {
    mean_ = DepthImage(d.width(), d.height(), std::nanf(""));
    count_ = Image<std::uint16_t>(d.width(), d.height(), 0);
  }
  require(d.width() == mean_.width() && d.height() == mean_.height(), "DepthAverager: frame is ",
          d.width(), " x ", d.height(), ", earlier ones ", mean_.width(), " x ", mean_.height());
  for (std::size_t i = 0; i < d.size(); ++i) {
    const float x = d.pixels()[i];
    float& m = mean_.pixels()[i];
    std::uint16_t& c = count_.pixels()[i];
    if (!std::isfinite(x)) continue;  // keeps the history; a hole does not erase it
    if (c == 0 || !std::isfinite(m) || std::abs(x - m) > motion_) {
      m = x;
      c = 1;
      continue;
    }
    if (c < frames_) ++c;
    m += (x - m) / c;
  }
}

}  // namespace hemline::vision
