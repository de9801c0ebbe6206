#include "hemline/sim/synthetic.hpp"

#include <cmath>
#include <limits>
#include <random>

namespace hemline::sim {

SyntheticScene SyntheticScene::tabletop(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> j(-0.05, 0.05);
  SyntheticScene s;
  // Axis-aligned boxes from their corners (min, max), drawn in this order from the seed.
  auto box = [&](const char* name, Eigen::Vector3d lo, Eigen::Vector3d hi, Rgb8 c) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = 0.5 * (lo + hi);
    s.objects.push_back({robot::make_box(name, X, hi - lo), c});
  };
  {
    const Eigen::Vector3d lo{-0.25 + j(rng), 0.05 + j(rng), 0.0};  // braces: in order
    const Eigen::Vector3d hi{-0.10 + j(rng), 0.20 + j(rng), 0.12};
    box("red box", lo, hi, Rgb8{200, 60, 40});
  }
  {
    const Eigen::Vector3d lo{0.10 + j(rng), -0.15 + j(rng), 0.0};
    const Eigen::Vector3d hi{0.22 + j(rng), -0.05 + j(rng), 0.25};
    box("blue box", lo, hi, Rgb8{40, 90, 200});
  }
  const Eigen::Vector3d c{0.05 + j(rng), 0.20 + j(rng), 0.07};
  s.objects.push_back({robot::make_sphere("ball", c, 0.07), Rgb8{230, 200, 40}});
  return s;
}

Camera SyntheticScene::default_camera() {
  return Camera(Intrinsics{}, look_at({0.0, -0.75, 0.75}, {0.0, 0.0, 0.0}));
}

void SyntheticScene::render(const Camera& camera, DepthImage& depth, ColorImage& color) const {
  const auto& K = camera.intrinsics();
  depth = DepthImage(K.width, K.height, std::numeric_limits<float>::quiet_NaN());
  color = ColorImage(K.width, K.height);
  const Eigen::Isometry3d& X = camera.X_world_camera().isometry();
  const Eigen::Vector3d o = X.translation();
  const Eigen::Vector3d light = Eigen::Vector3d(0.3, -0.5, 1.0).normalized();
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d dc = camera.ray(u, v);
      const Eigen::Vector3d d = X.linear() * dc;
      double best = 10.0 / dc.z();  // 10 m along the optical axis
      Rgb8 c{};
      Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
      bool hit = false;
      auto take = [&](double t, Rgb8 col, const Eigen::Vector3d& normal) {
        if (t > 0 && t < best) {
          best = t;
          c = col;
          n = normal;
          hit = true;
        }
      };
      for (double plane_z : {0.0, floor_z_m}) {
        if (std::abs(d.z()) < 1e-12) continue;
        const double t = (plane_z - o.z()) / d.z();
        const Eigen::Vector3d p = o + t * d;
        const bool on_table =
            std::abs(p.x()) <= table_half_size_m && std::abs(p.y()) <= table_half_size_m;
        if (plane_z == 0.0 && !on_table) continue;
        const bool check = (static_cast<int>(std::floor(p.x() / 0.1)) +
                            static_cast<int>(std::floor(p.y() / 0.1))) %
                               2 ==
                           0;
        take(t,
             plane_z == 0.0 ? (check ? Rgb8{120, 100, 80} : Rgb8{150, 130, 100}) : Rgb8{60, 60, 60},
             Eigen::Vector3d::UnitZ());
      }
      for (const Object& ob : objects)
        if (const auto h = robot::ray_hit(ob.shape, o, d)) take(h->t, ob.color, h->normal);
      if (!hit) continue;
      depth(u, v) = static_cast<float>(best * dc.z());
      const double shade = 0.35 + 0.65 * std::max(0.0, n.dot(light));
      color(u, v) =
          Rgb8{static_cast<std::uint8_t>(c.r * shade), static_cast<std::uint8_t>(c.g * shade),
               static_cast<std::uint8_t>(c.b * shade)};
    }
  }
}

Frame SyntheticScene::render_frame(const Camera& camera, double time_s) const {
  DepthImage depth;
  ColorImage color;
  render(camera, depth, color);
  return make_frame(depth, camera, color, time_s);
}

}  // namespace hemline::sim
