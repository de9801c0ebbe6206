// A virtual Kinect v1 (thesis 4.1.1): 640 × 480 depth (metric and raw 11-bit) with a registered
// colour image and per-pixel ground truth, 57° × 43° field of view, 0.5–4 m range.
//
// Noise model, applied per pixel to the exact render (deterministic for a seed):
//  1. lateral jitter: the pixel takes the surface seen at (u + δu, v + δv), δ ~ N(0, σ_L²) rounded
//     to whole pixels, σ_L = 0.8 + 0.035 θ/(π/2 − θ) px (Nguyen, Izadi & Lovell 2012, θ = angle
//     between the surface normal and the viewing ray);
//  2. axial noise: σ_z(z, θ) = 0.0012 + 0.0019 (z − 0.4)² + 0.0001/√z · θ²/(π/2 − θ)² m (ibid.),
//     Nguyen et al. measured the sensor's output, which includes the disparity quantisation, so the
//     Gaussian added before quantising has σ = √(σ_z² − q²/12) (q = quantisation step at z) and
//     the output's standard deviation is σ_z;
//  3. disparity quantisation: depth → nearest raw 11-bit value → depth (step ≈ 0.00307 z² m);
//  4. dropout: no measurement outside [min_range, max_range], in the projector's shadow (a point
//     the projector, `baseline` metres along the camera's +x axis, cannot see), and at grazing
//     angles (probability rising linearly from 0 at `grazing_start_deg` to 1 at
//     `grazing_max_deg`).
// Ground-truth labels are the exact render's (also where the depth dropped out).
#pragma once

#include <cstdint>
#include <vector>

#include "hemline/core/camera.hpp"
#include "hemline/core/frame.hpp"
#include "hemline/sim/render.hpp"

namespace hemline::sim {

struct KinectNoise {
  bool enabled = true;      ///< false: exact depth (still quantised if `quantise`)
  bool quantise = true;     ///< disparity quantisation through the raw 11-bit model
  bool shadow = true;       ///< projector shadow
  double axial_a = 0.0012;  ///< σ_z = a + b (z − z0)² + c/√z · θ²/(π/2 − θ)²
  double axial_b = 0.0019;
  double axial_z0 = 0.4;
  double axial_c = 0.0001;
  double lateral_px = 0.8;  ///< σ_L = lateral_px + lateral_c θ/(π/2 − θ)
  double lateral_c = 0.035;
  double min_range = 0.5, max_range = 4.0;  ///< metres (thesis 4.1.1)
  double grazing_start_deg = 70, grazing_max_deg = 80;
  double shadow_tolerance = 0.01;  ///< relative depth margin of the projector visibility test
  /// @throws InvalidArgument (naming `who`) for negative or non-finite values, an empty range or
  ///   grazing_start_deg > grazing_max_deg ≥ 90.
  void validate(const std::string& who) const;
};

struct KinectSettings {
  Intrinsics intrinsics = Intrinsics::from_fov(640, 480, 57.0, 43.0);
  double baseline = 0.075;  ///< projector offset along the depth camera's +x axis (m)
  KinectDepthModel depth_model;
  KinectNoise noise;
  int threads = 0;  ///< ≤ 0: all hardware threads
  /// Fill KinectCapture::truth.normal too (3.7 MB per 640 × 480 frame that no task reads; the
  /// other truth channels always).
  bool truth_normals = false;
  void validate(const std::string& who) const;
};

struct KinectCapture {
  Frame frame;        ///< noisy metric depth, registered colour, cloud (label = object id)
  RawDepthImage raw;  ///< raw 11-bit values (2047 = no measurement)
  /// The exact render and the ground truth: depth (NaN = nothing), normals (when
  /// KinectSettings::truth_normals, else empty), incidence, noise-free colour, object id
  /// (0 = nothing), element id (garment particle + 1), part id (opening index + 1).
  RenderResult truth;
  BinaryImage shadow;  ///< 1 where the projector's pattern does not reach a seen surface
};

class VirtualKinect {
 public:
  /// X_world_camera: the depth camera's optical frame in the world.
  /// @throws InvalidArgument for invalid settings.
  explicit VirtualKinect(const Pose& X_world_camera, const KinectSettings& settings = {});
  /// The optical frame of a camera `distance` from `target`, looking at it from `elevation_deg`
  /// above the horizontal, placed in the direction `azimuth_deg` (about world z, 0 = +x) from
  /// the target; image rows run downward, the image's x axis is horizontal.
  /// @throws InvalidArgument for distance ≤ 0, |elevation| ≥ 90° or non-finite values.
  static Pose looking_at(const Eigen::Vector3d& target, double distance = 1.1,
                         double elevation_deg = 45.0, double azimuth_deg = 0.0);

  const Camera& camera() const { return camera_; }
  /// The projector as a camera: offset by the baseline, the depth camera's intrinsics widened so
  /// that the pattern covers the camera's view from min_range on.
  const Camera& projector() const { return projector_; }
  const KinectSettings& settings() const { return settings_; }

  /// The model's standard deviations at depth z and angle θ (radians).
  double axial_sigma(double z, double theta) const;
  double lateral_sigma_px(double theta) const;

  /// Renders and degrades one frame. `seed` fixes the noise (frames of a sequence use different
  /// seeds). @throws InvalidArgument for an invalid scene.
  KinectCapture capture(const RenderScene& scene, std::uint64_t seed, double time_s = 0.0) const;
  /// The same into `out`, reusing its memory (a frame loop allocates nothing).
  void capture(const RenderScene& scene, std::uint64_t seed, KinectCapture& out,
               double time_s = 0.0) const;

 private:
  KinectSettings settings_;
  Camera camera_, projector_;
  // Per-pixel loop tables (exact model values sampled finely; see the constructor).
  /// cos θ = k / kCos: σ_L (px), the grazing factor θ² / (π/2 − θ)², the dropout probability.
  std::vector<float> by_cos_lateral_;
  std::vector<double> by_cos_grazing_, by_cos_dropout_;
  struct ZRow {
    double base, grazing, q2;  ///< a + b (z − z0)², c / √z, q(z)² / 12
  };
  std::vector<ZRow> by_z_;          ///< z = k · kZStep
  std::vector<double> raw_metres_;  ///< raw → metres
};

}  // namespace hemline::sim
