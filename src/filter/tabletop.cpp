#include "hemline/filter/tabletop.hpp"

#include <algorithm>

#include "hemline/core/error.hpp"

namespace hemline::filter {

using robot::make_box;

Tabletop tabletop_from_plane(const OrganizedCloud& cloud, const Eigen::Vector3d& up,
                             const TabletopOptions& o) {
  require(up.allFinite() && up.norm() > 0, "tabletop_from_plane: up must be a non-zero direction");
  require(o.extent_percentile >= 0 && o.extent_percentile < 0.5,
          "tabletop_from_plane: extent_percentile must lie in [0, 0.5)");
  vision::PlaneFitOptions po = o.plane;
  po.orient_towards = up;
  Tabletop t;
  t.fit = vision::fit_plane_ransac(cloud, po);
  if (!t.fit.found) return t;
  const Eigen::Vector3d n = t.fit.plane.normal;
  // A frame on the plane: z = normal, x/y in the plane.
  const Eigen::Vector3d ref =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d ex = n.cross(ref).normalized(), ey = n.cross(ex);
  const Eigen::Vector3d origin = -t.fit.plane.d * n;
  std::vector<double> xs, ys;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.is_valid(i)) continue;
    const Eigen::Vector3d p = cloud.xyz()[i].cast<double>();
    if (std::abs(t.fit.plane.signed_distance(p)) > po.inlier_threshold_m) continue;
    xs.push_back(ex.dot(p - origin));
    ys.push_back(ey.dot(p - origin));
  }
  if (xs.size() < 3) return t;
  auto pct = [&](std::vector<double>& v, double q) {
    const std::size_t k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
    return v[k];
  };
  const double x0 = pct(xs, o.extent_percentile), x1 = pct(xs, 1 - o.extent_percentile);
  const double y0 = pct(ys, o.extent_percentile), y1 = pct(ys, 1 - o.extent_percentile);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() << ex, ey, n;
  X.translation() = origin + ex * 0.5 * (x0 + x1) + ey * 0.5 * (y0 + y1);
  t.tabletop = make_box("tabletop", X, {x1 - x0, y1 - y0, 2 * o.table_half_thickness_m});
  Eigen::Isometry3d W = X;
  W.translation() += n * 0.5 * o.workspace_height_m;
  t.workspace = make_box("workspace", W,
                         {x1 - x0 + 2 * o.workspace_margin_m, y1 - y0 + 2 * o.workspace_margin_m,
                          o.workspace_height_m});
  t.found = true;
  return t;
}

}  // namespace hemline::filter
