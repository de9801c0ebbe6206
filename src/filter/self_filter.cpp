#include "hemline/filter/self_filter.hpp"

#include <cmath>

#include "hemline/core/error.hpp"

namespace hemline::filter {

RobotVolume::RobotVolume(std::span<const robot::Primitive> primitives, double padding_m)
    : primitives_(primitives.begin(), primitives.end()), padding_(padding_m) {
  require(std::isfinite(padding_m) && padding_m >= 0, "RobotVolume: padding ", padding_m,
          " m must be finite and >= 0");
  bounds_.reserve(primitives_.size());
  for (const robot::Primitive& p : primitives_) {
    p.validate("RobotVolume");
    // The exact inside test decides; the bounds only cull, so they are widened by a margin far
    // above rounding.
    Eigen::AlignedBox3d b = p.world_bounds(padding_m);
    if (std::isfinite(b.min().x()))
      b = Eigen::AlignedBox3d(b.min() - Eigen::Vector3d::Constant(1e-9),
                              b.max() + Eigen::Vector3d::Constant(1e-9));
    bounds_.push_back(b);
  }
}

bool RobotVolume::contains(const Eigen::Vector3d& p) const {
  if (!p.allFinite()) return false;
  for (std::size_t i = 0; i < primitives_.size(); ++i)
    if (bounds_[i].contains(p) && primitives_[i].contains(p, padding_)) return true;
  return false;
}

std::vector<std::uint8_t> robot_points(std::span<const Eigen::Vector3d> points,
                                       const RobotVolume& robot) {
  std::vector<std::uint8_t> out(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i) out[i] = robot.contains(points[i]) ? 1 : 0;
  return out;
}

BinaryImage robot_pixels(const OrganizedCloud& cloud, const RobotVolume& robot,
                         const RobotPixelOptions& o) {
  const int W = cloud.width(), H = cloud.height();
  require(cloud.is_organized(), "robot_pixels: the cloud is not organized (", W, " x ", H, ")");
  require(o.grow_px >= 0, "robot_pixels: grow_px = ", o.grow_px, " must be >= 0");
  const PixelBox b = o.region.value_or(PixelBox{0, 0, W, H});
  require(b.u0 >= 0 && b.v0 >= 0 && b.u1 <= W && b.v1 <= H && b.u0 <= b.u1 && b.v0 <= b.v1,
          "robot_pixels: region [", b.u0, ", ", b.u1, ") x [", b.v0, ", ", b.v1,
          ") is not within the ", W, " x ", H, " image");
  BinaryImage mask(W, H, 0);
  const int g = o.grow_px;
  for (int v = b.v0; v < b.v1; ++v)
    for (int u = b.u0; u < b.u1; ++u) {
      const Eigen::Vector3f& p = cloud.xyz(u, v);
      if (!p.allFinite() || !robot.contains(p.cast<double>())) continue;
      for (int dv = -g; dv <= g; ++dv)
        for (int du = -g; du <= g; ++du)
          if (mask.contains(u + du, v + dv)) mask(u + du, v + dv) = 1;
    }
  return mask;
}

}  // namespace hemline::filter
