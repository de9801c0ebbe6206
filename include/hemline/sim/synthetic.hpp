// A small analytic scene — a table (the plane z = 0 within ±table_half_size_m), a floor, and
// coloured primitives (robot::Primitive, the one shape vocabulary) — ray-cast exactly by any
// Camera (robot::ray_hit): known-answer data for tests, benchmarks and the demo when no recorded
// data is at hand. World frame: z up, the table top is the plane z = 0.
#pragma once

#include <cstdint>
#include <vector>

#include "hemline/core/camera.hpp"
#include "hemline/core/frame.hpp"
#include "hemline/robot/primitive.hpp"

namespace hemline::sim {

struct SyntheticScene {
  struct Object {
    robot::Primitive shape;
    Rgb8 color;
  };
  double table_half_size_m = 0.6;  ///< table = square |x|, |y| <= this at z = 0; floor elsewhere
  double floor_z_m = -0.75;
  std::vector<Object> objects;

  /// A table with two boxes and a ball, positions jittered by the seed.
  static SyntheticScene tabletop(std::uint32_t seed = 0);
  /// A Kinect-like camera (640 × 480, fx = fy = 525) about 1 m from the table centre, ~45° down.
  static Camera default_camera();

  /// Exact depth (metres along the camera axis, NaN where nothing is hit within 10 m) and colour
  /// (Lambertian shading of the first surface hit).
  void render(const Camera& camera, DepthImage& depth, ColorImage& color) const;
  /// render() as a Frame (cloud in the world frame, coloured).
  Frame render_frame(const Camera& camera, double time_s = 0.0) const;
};

}  // namespace hemline::sim
