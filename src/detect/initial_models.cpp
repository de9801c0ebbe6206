#include "hemline/detect/initial_models.hpp"

#include <cmath>

#include "hemline/core/error.hpp"
#include "hemline/topology/curves.hpp"

namespace hemline::detect {

InitialModels initial_models(const SpreadDetection& d, const model::AbcmParams& abcm,
                             const model::SkeletonParams& skeleton, double branch_spacing_m) {
  require(d.status == SpreadStatus::Ok, "initial_models: the detection's status is '",
          to_string(d.status), "', not ok");
  require(std::isfinite(branch_spacing_m) && branch_spacing_m > 0,
          "initial_models: branch spacing ", branch_spacing_m, " must be > 0");
  require(d.skeleton_ends.size() == d.openings.size(),
          "initial_models: one skeleton end per opening needed");
  InitialModels m;
  for (const SpreadOpening& o : d.openings) {
    std::vector<model::Vec3> loop(o.abcm_points.begin(), o.abcm_points.end());
    const Eigen::Vector3d mid = 0.5 * (o.a + o.b);
    if (topology::area_vector(loop).dot(d.skeleton_center - mid) < 0)
      std::reverse(loop.begin(), loop.end());
    m.abcms.push_back(model::add_abcm(m.system, loop, abcm));
  }
  std::vector<std::vector<model::Vec3>> branches;
  for (const Eigen::Vector3d& end : d.skeleton_ends) {
    const double len = (end - d.skeleton_center).norm();
    const int n = std::max(1, static_cast<int>(std::lround(len / branch_spacing_m)));
    std::vector<model::Vec3> b;
    for (int k = 1; k <= n; ++k)
      b.push_back(d.skeleton_center + (end - d.skeleton_center) * (static_cast<double>(k) / n));
    branches.push_back(std::move(b));
  }
  m.skeleton = model::add_skeleton(m.system, d.skeleton_center, branches, m.abcms, skeleton);
  return m;
}

}  // namespace hemline::detect
