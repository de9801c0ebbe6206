#include "hemline/sim/kinect.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "fast_math.hpp"
#include "hemline/core/error.hpp"
#include "hemline/core/hash.hpp"

namespace hemline::sim {
namespace {

using detail::floor_to_int;
using detail::round_to_int;
constexpr double kHalfPi = 1.5707963267948966;
constexpr int kCos = 4096;       // cos θ table resolution
constexpr double kZStep = 5e-4;  // depth table resolution (m), linearly interpolated

// Standard normal quantiles at k / N (the ends at 1/16 of a step from 0 and 1), built once by
// bisection on erfc; a 16-bit uniform b, read as the interval midpoint (b + ½) / 2¹⁶, maps to a
// normal deviate by linear interpolation between them (|deviate| ≤ 4.3; the table is
// antisymmetric, so b and 2¹⁶ − 1 − b give opposite deviates).
class NormalTable {
 public:
  static constexpr int N = 8192;  // 13 index bits, 3 interpolation bits
  NormalTable() {
    for (int k = 0; k <= N; ++k) {
      const double p = std::clamp(static_cast<double>(k) / N, 1.0 / (16 * N), 1 - 1.0 / (16 * N));
      double lo = -8, hi = 8;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
      }
      q_[k] = static_cast<float>(0.5 * (lo + hi));
    }
  }
  float operator()(std::uint32_t bits16) const {
    const std::uint32_t k = bits16 >> 3;
    const float f = static_cast<float>(bits16 & 7U) * 0.125F + 0.0625F;
    return q_[k] + f * (q_[k + 1] - q_[k]);
  }

 private:
  std::array<float, N + 1> q_{};
};

const NormalTable& normal_table() {
  static const NormalTable t;
  return t;
}

}  // namespace

void KinectNoise::validate(const std::string& who) const {
  for (double v : {axial_a, axial_b, axial_z0, axial_c, lateral_px, lateral_c, min_range, max_range,
                   grazing_start_deg, grazing_max_deg, shadow_tolerance})
    require(std::isfinite(v) && v >= 0, who, ": Kinect noise parameters must be finite and >= 0");
  require(min_range < max_range, who, ": Kinect range [", min_range, ", ", max_range, "] is empty");
  require(grazing_start_deg <= grazing_max_deg && grazing_max_deg <= 90, who,
          ": grazing angles must satisfy start ", grazing_start_deg, " <= max ", grazing_max_deg,
          " <= 90 degrees");
}

void KinectSettings::validate(const std::string& who) const {
  intrinsics.validate(who);
  require(std::isfinite(baseline), who, ": Kinect baseline must be finite");
  depth_model.validate(who);
  noise.validate(who);
}

VirtualKinect::VirtualKinect(const Pose& X_world_camera, const KinectSettings& settings)
    : settings_(settings) {
  settings_.validate("VirtualKinect");
  camera_ = Camera(settings_.intrinsics, X_world_camera);
  Eigen::Isometry3d X = X_world_camera.isometry();
  X.translate(Eigen::Vector3d(settings_.baseline, 0, 0));
  // The real projector's pattern covers the camera's whole view from min_range on. A point seen
  // at column u lies at column u − b f / z of the projector (rectified: in the same row), so the
  // projector camera is the depth camera's pixel grid widened by the largest disparity
  // (b f / min_range) on the side the points move to: the left for b > 0.
  Intrinsics P = settings_.intrinsics;
  const int margin =
      static_cast<int>(std::ceil(std::abs(settings_.baseline) * P.fx / settings_.noise.min_range)) +
      8;
  P.width += margin;
  if (settings_.baseline > 0) P.cx += margin;
  projector_ = Camera(P, Pose(X_world_camera.parent(), "projector", X));

  // σ_z(z, θ) = base(z) + grazing(z) · g(θ); σ_L(θ); the quantisation q(z)²/12; raw → metres.
  const KinectNoise& n = settings_.noise;
  for (int k = 0; k <= kCos; ++k) {
    const double th = std::min(std::acos(static_cast<double>(k) / kCos), kHalfPi - 1e-6);
    by_cos_lateral_.push_back(static_cast<float>(lateral_sigma_px(th)));
    by_cos_grazing_.push_back(th * th / ((kHalfPi - th) * (kHalfPi - th)));
    const double deg = th * 180 / M_PI;
    by_cos_dropout_.push_back(deg <= n.grazing_start_deg ? 0.0
                              : deg >= n.grazing_max_deg
                                  ? 1.0
                                  : (deg - n.grazing_start_deg) /
                                        (n.grazing_max_deg - n.grazing_start_deg));
  }
  const int nz = static_cast<int>(std::ceil((n.max_range + 0.5) / kZStep)) + 2;
  for (int k = 0; k < nz; ++k) {
    const double z = std::max(k * kZStep, 1e-3);
    by_z_.push_back({n.axial_a + n.axial_b * (z - n.axial_z0) * (z - n.axial_z0),
                     n.axial_c / std::sqrt(z), 0.0});
    const double q = settings_.depth_model.quantisation_step_m(z);
    by_z_.back().q2 = q * q / 12;
  }
  for (int r = 0; r < 2048; ++r)
    raw_metres_.push_back(settings_.depth_model.raw_to_metres(static_cast<std::uint16_t>(r)));
}

Pose VirtualKinect::looking_at(const Eigen::Vector3d& target, double distance, double elevation_deg,
                               double azimuth_deg) {
  require(target.allFinite() && std::isfinite(distance) && distance > 0 &&
              std::isfinite(elevation_deg) && std::abs(elevation_deg) < 90 &&
              std::isfinite(azimuth_deg),
          "VirtualKinect::looking_at: need a finite target, distance > 0 (got ", distance,
          ") and |elevation| < 90 degrees (got ", elevation_deg, ")");
  const double e = elevation_deg * M_PI / 180, a = azimuth_deg * M_PI / 180;
  const Eigen::Vector3d eye =
      target +
      distance * Eigen::Vector3d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R << x, y, z;
  return Pose::from_rotation_translation("world", "kinect", R, eye);
}

double VirtualKinect::axial_sigma(double z, double theta) const {
  const KinectNoise& n = settings_.noise;
  const double t = std::min(std::abs(theta), kHalfPi - 1e-6);
  return n.axial_a + n.axial_b * (z - n.axial_z0) * (z - n.axial_z0) +
         n.axial_c / std::sqrt(z) * t * t / ((kHalfPi - t) * (kHalfPi - t));
}

double VirtualKinect::lateral_sigma_px(double theta) const {
  const KinectNoise& n = settings_.noise;
  const double t = std::min(std::abs(theta), kHalfPi - 1e-6);
  return n.lateral_px + n.lateral_c * t / (kHalfPi - t);
}

KinectCapture VirtualKinect::capture(const RenderScene& scene, std::uint64_t seed,
                                     double time_s) const {
  KinectCapture out;
  capture(scene, seed, out, time_s);
  return out;
}

void VirtualKinect::capture(const RenderScene& scene, std::uint64_t seed, KinectCapture& out,
                            double time_s) const {
  const KinectNoise& nz = settings_.noise;
  const Intrinsics& K = settings_.intrinsics;
  const Intrinsics& PK = projector_.intrinsics();
  const int threads =
      settings_.threads > 0 ? settings_.threads : std::max(1, omp_get_max_threads());
  const int W = K.width, H = K.height;
  const std::size_t n = static_cast<std::size_t>(W) * H;
  const float nan = std::nanf("");
  RenderResult& r = out.truth;
  render(scene, camera_, r, threads, RenderChannels{settings_.truth_normals});

  // Output buffers, reused when their sizes match.
  if (out.shadow.size() != n) out.shadow = BinaryImage(W, H, 0);
  if (out.raw.size() != n) out.raw = RawDepthImage(W, H, 0);
  Frame& f = out.frame;
  if (f.depth.size() != n) f.depth = DepthImage(W, H, nan);
  if (f.color.size() != n || f.color.width() != W) f.color = ColorImage(W, H);  // filled below
  f.camera = camera_;
  f.time_s = time_s;
  if (f.cloud.size() != n || f.cloud.width() != W) f.cloud = OrganizedCloud(W, H);
  if (f.cloud.rgb().size() != n) f.cloud.enable_rgb();
  if (f.cloud.label().size() != n) f.cloud.enable_label();
  f.cloud.clear_normal();
  f.cloud.clear_intensity();

  thread_local DepthImage pd;
  if (nz.shadow) render_depth(scene, projector_, pd, threads);
  const double b = settings_.baseline;
  const NormalTable& gauss = normal_table();
  const KinectDepthModel& dm = settings_.depth_model;
  const double cos_max = std::cos(nz.grazing_max_deg * M_PI / 180);
  const double cos_start = std::cos(nz.grazing_start_deg * M_PI / 180);
  const double inv_a = 1.0 / dm.a;
  const double ifx = 1 / K.fx, ify = 1 / K.fy;
  const Eigen::Isometry3f X = camera_.X_world_camera().isometry().cast<float>();
  const DepthImage& proj = pd;

  // Pass 1: the projector's shadow on the exact surface; per row in two sweeps (where each
  // point falls in the projector, then the projector's depths there), as the noise pass below.
#pragma omp parallel num_threads(threads)
  {
    // Row buffers per thread (not thread_local: in position-independent code, as the library is
    // built, each thread_local's address is a call).
    std::vector<std::int32_t> pu0(W), pv0(W);  // pu0 = INT32_MIN: nothing to test
    std::vector<double> pz(W);
#pragma omp for schedule(dynamic, 8)
    for (int v = 0; v < H; ++v) {
      std::uint8_t* shadow_row = out.shadow.data() + static_cast<std::size_t>(v) * W;
      for (int u = 0; u < W; ++u) {
        pu0[u] = std::numeric_limits<std::int32_t>::min();
        shadow_row[u] = 0;
        const float z = r.depth(u, v);
        if (!nz.shadow || !std::isfinite(z)) continue;
        const Eigen::Vector3d p((u - K.cx) * ifx * z - b, (v - K.cy) * ify * z, z);
        const double iz = 1 / p.z();
        const double pu = PK.fx * p.x() * iz + PK.cx, pv = PK.fy * p.y() * iz + PK.cy;
        shadow_row[u] = 1;  // unless a projector pixel around it sees at least as far
        if (p.z() > 0 && pu >= -1 && pv >= -1 && pu < PK.width && pv < PK.height) {
          pu0[u] = floor_to_int(pu);
          pv0[u] = floor_to_int(pv);
          pz[u] = p.z();
        }
      }
      for (int u = 0; u < W; ++u) {
        if (pu0[u] == std::numeric_limits<std::int32_t>::min()) continue;
        bool lit = false;
        for (int dv = 0; dv <= 1 && !lit; ++dv)
          for (int du = 0; du <= 1 && !lit; ++du) {
            const int uu = pu0[u] + du, vv = pv0[u] + dv;
            if (!proj.contains(uu, vv)) continue;
            const float d = proj(uu, vv);
            lit = !std::isfinite(d) || pz[u] <= d * (1 + nz.shadow_tolerance);
          }
        if (lit) shadow_row[u] = 0;
      }
    }
  }

  // Pass 2: jitter, noise, quantisation, dropout; the raw image and the cloud.
  const float* depth = r.depth.data();
  const float* incidence = r.incidence.data();
  const std::uint8_t* shadow = out.shadow.data();
  const bool jitter = nz.enabled;
  const bool dropout = nz.enabled && nz.grazing_max_deg > nz.grazing_start_deg;
  const float cos_start_f = static_cast<float>(cos_start), cos_max_f = static_cast<float>(cos_max);
  const double z_noise_max = nz.max_range + 0.4;
  const int zrows = static_cast<int>(by_z_.size()) - 2;
  // Per row in three sweeps (the same arithmetic as one): which pixel each measurement sees,
  // its noisy depth, then quantisation and the cloud. Split, each pixel's chain of dependent
  // operations is short, and the processor overlaps many pixels of a sweep.
#pragma omp parallel num_threads(threads)
  {
    std::vector<std::int32_t> seen(W);  // the pixel measured, −1: none
    std::vector<std::uint64_t> draw(W);
    std::vector<double> zrow(W);
#pragma omp for schedule(dynamic, 8)
    for (int v = 0; v < H; ++v) {
      const std::size_t row = static_cast<std::size_t>(v) * W;
      for (int u = 0; u < W; ++u) {
        const std::size_t i = row + u;
        seen[u] = -1;
        if (!std::isfinite(depth[i])) continue;
        // One 64-bit draw per pixel, split into four 16-bit uniforms: lateral u and v, dropout,
        // axial.
        const std::uint64_t h = splitmix64(seed ^ (i * 0x9e3779b97f4a7c15ULL));
        draw[u] = h;
        std::size_t j = i;  // the pixel whose surface this measurement sees
        if (jitter) {
          const float sl = by_cos_lateral_[round_to_int(incidence[i] * kCos)];
          const int su = u + round_to_int(sl * gauss(static_cast<std::uint32_t>(h & 0xffffU)));
          const int sv =
              v + round_to_int(sl * gauss(static_cast<std::uint32_t>((h >> 16) & 0xffffU)));
          if (su < 0 || sv < 0 || su >= W || sv >= H) continue;
          j = static_cast<std::size_t>(sv) * W + su;
          if (!std::isfinite(depth[j])) continue;
        }
        if (!shadow[j]) seen[u] = static_cast<std::int32_t>(j);
      }
      for (int u = 0; u < W; ++u) {
        double z = std::numeric_limits<double>::quiet_NaN();
        if (seen[u] >= 0) {
          const std::size_t j = static_cast<std::size_t>(seen[u]);
          const std::uint64_t h = draw[u];
          const float c = incidence[j];
          double zz = depth[j];
          bool ok = c >= cos_max_f;
          if (ok && jitter) {
            const int kc = round_to_int(c * kCos);
            if (dropout && c < cos_start_f)
              ok = static_cast<double>((h >> 32) & 0xffffU) * (1.0 / 65536) >= by_cos_dropout_[kc];
            if (ok && zz < z_noise_max) {
              const double x = zz * (1 / kZStep);
              const int k = std::min(static_cast<int>(x), zrows);
              const double t = x - k;
              const ZRow& r0 = by_z_[k];
              const ZRow& r1 = by_z_[k + 1];
              double sd = r0.base + t * (r1.base - r0.base) +
                          (r0.grazing + t * (r1.grazing - r0.grazing)) * by_cos_grazing_[kc];
              if (nz.quantise)
                sd = std::sqrt(std::max(0.0, sd * sd - (r0.q2 + t * (r1.q2 - r0.q2))));
              zz += sd * gauss(static_cast<std::uint32_t>(h >> 48));
            }
          }
          if (ok && zz >= nz.min_range && zz <= nz.max_range) z = zz;
        }
        zrow[u] = z;
      }
      for (int u = 0; u < W; ++u) {
        const std::size_t i = row + u;
        double z = zrow[u];
        // KinectDepthModel::metres_to_raw / raw_to_metres, inlined.
        std::uint16_t raw = dm.invalid_raw;
        if (z > 0) {
          const double x = (1.0 / z - dm.b) * inv_a;
          if (x >= -0.5 && x < 2047.5) {
            const int rr = round_to_int(x);
            if (dm.a * rr + dm.b > 0) raw = static_cast<std::uint16_t>(rr);
          }
        }
        if (raw == dm.invalid_raw) {
          z = std::numeric_limits<double>::quiet_NaN();  // not representable by the sensor
        } else if (nz.quantise) {
          z = raw_metres_[raw];
        }
        out.raw.data()[i] = raw;
        f.depth.data()[i] = static_cast<float>(z);
        f.cloud.xyz()[i] =
            std::isfinite(z)
                ? Eigen::Vector3f(X * Eigen::Vector3f(static_cast<float>((u - K.cx) * ifx * z),
                                                      static_cast<float>((v - K.cy) * ify * z),
                                                      static_cast<float>(z)))
                : Eigen::Vector3f::Constant(nan);
      }
      // Colour and labels are the render's, copied a row at a time.
      std::copy_n(r.color.data() + row, W, f.color.data() + row);
      std::copy_n(r.color.data() + row, W, f.cloud.rgb().data() + row);
      std::copy_n(r.object_id.data() + row, W, f.cloud.label().data() + row);
    }
  }
}

}  // namespace hemline::sim
