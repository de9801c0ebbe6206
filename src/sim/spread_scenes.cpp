#include "hemline/sim/spread_scenes.hpp"

#include <Eigen/Eigenvalues>
#include <array>
#include <limits>

#include "hemline/core/error.hpp"

namespace hemline::sim {

std::vector<SpreadScene> spread_test_set(double deformed_drop_m) {
  require(std::isfinite(deformed_drop_m) && deformed_drop_m >= 0,
          "spread_test_set: drop height must be >= 0");
  struct Size {
    GarmentKind kind;
    GarmentDims dims;
  };
  // Child sizes (the thesis's test set was child garments), three shapes per category.
  const std::vector<std::vector<Size>> sizes{
      {{GarmentKind::LegWarmer, {{"circumference", 0.26}, {"length", 0.30}}},
       {GarmentKind::LegWarmer, {{"circumference", 0.30}, {"length", 0.38}}},
       {GarmentKind::LegWarmer, {{"circumference", 0.36}, {"length", 0.45}}}},
      {{GarmentKind::Pants,
        {{"waist_circumference", 0.56},
         {"length", 0.45},
         {"crotch_depth", 0.16},
         {"hem_circumference", 0.24}}},
       {GarmentKind::Pants,
        {{"waist_circumference", 0.64},
         {"length", 0.55},
         {"crotch_depth", 0.19},
         {"hem_circumference", 0.28}}},
       {GarmentKind::Pants,
        {{"waist_circumference", 0.72},
         {"length", 0.62},
         {"crotch_depth", 0.24},
         {"hem_circumference", 0.30}}}},
      {{GarmentKind::Sweater,
        {{"chest_circumference", 0.64},
         {"length", 0.34},
         {"sleeve_length", 0.22},
         {"sleeve_circumference", 0.22},
         {"neck_width", 0.12},
         {"neck_depth", 0.03}}},
       {GarmentKind::Sweater,
        {{"chest_circumference", 0.72},
         {"length", 0.40},
         {"sleeve_length", 0.26},
         {"sleeve_circumference", 0.24},
         {"neck_width", 0.14},
         {"neck_depth", 0.04}}},
       {GarmentKind::Sweater,
        {{"chest_circumference", 0.76},
         {"length", 0.45},
         {"sleeve_length", 0.28},
         {"sleeve_circumference", 0.26},
         {"neck_width", 0.16},
         {"neck_depth", 0.05}}}}};
  const std::array<std::array<double, 3>, 4> poses{
      {{0.0, 0.0, 0.0}, {0.04, -0.03, 12.0}, {-0.03, 0.04, -18.0}, {0.02, 0.05, 180.0}}};
  const std::array<Texture, 3> garment_textures{
      Texture::stripes({200, 40, 50}, {235, 225, 210}, 0.04, Eigen::Vector3d::UnitY()),
      Texture::solid({40, 90, 190}), Texture::solid({230, 200, 60})};
  std::vector<SpreadScene> out;
  for (const char* table : {"black", "multicoloured"})
    for (std::size_t c = 0; c < sizes.size(); ++c)
      for (std::size_t s = 0; s < sizes[c].size(); ++s)
        for (std::size_t p = 0; p < poses.size(); ++p) {
          SpreadScene sc;
          sc.category = to_string(sizes[c][s].kind);
          sc.table = table;
          sc.size = static_cast<int>(s);
          sc.pose = static_cast<int>(p);
          sc.drop_height = deformed_drop_m;
          sc.id = to_message(sc.category, "-size", s, "-pose", p, "-", table);
          SceneDescription& d = sc.scene;
          d.source = "spread test set: " + sc.id;
          d.robot = false;
          d.table_half_size = {0.7, 0.7};
          d.table_texture =
              std::string(table) == "black" ? Texture::solid({22, 22, 24}) : Texture::patches(0.06);
          d.kinect_target = Eigen::Vector3d::Zero();
          d.kinect_distance = 1.15;
          d.kinect_elevation_deg = 70;
          d.kinect_azimuth_deg = 180;
          GarmentPlacement g;
          g.name = "garment";
          g.kind = sizes[c][s].kind;
          g.options.dims = sizes[c][s].dims;
          g.options.spacing = 0.01;
          g.material = woven_material();
          g.position = {poses[p][0], poses[p][1]};
          g.yaw_deg = poses[p][2] + (g.kind == GarmentKind::Sweater ? 90.0 : 0.0);
          g.drop_height = deformed_drop_m;
          g.texture = garment_textures[(c + s + p) % garment_textures.size()];
          d.garments = {g};
          out.push_back(std::move(sc));
        }
  return out;
}

std::vector<TruthOpening> spread_truth(const Workcell& w, std::size_t index) {
  require(index < w.garments().size(), "spread_truth: garment ", index, " of ",
          w.garments().size());
  const GarmentState& g = w.garments()[index];
  const auto& x = g.cloth->positions();
  std::vector<TruthOpening> out;
  for (const Opening& o : g.garment.openings) {
    require(o.loop.size() >= 2, "spread_truth: opening '", o.name, "' has < 2 particles");
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int v : o.loop) mean += x[v].head<2>();
    mean /= static_cast<double>(o.loop.size());
    Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
    for (int v : o.loop) {
      const Eigen::Vector2d d = x[v].head<2>() - mean;
      C += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
    const Eigen::Vector2d axis = es.eigenvectors().col(1);
    // The extreme particles along it: the opening's ends (for a curved opening such as a
    // neckline, the chord between its corners, as an annotator would mark it).
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    Eigen::Vector2d a = mean, b = mean;
    for (int v : o.loop) {
      const double t = axis.dot(x[v].head<2>() - mean);
      if (t < lo) lo = t, a = x[v].head<2>();
      if (t > hi) hi = t, b = x[v].head<2>();
    }
    out.push_back({o.name, {a.x(), a.y(), 0.0}, {b.x(), b.y(), 0.0}});
  }
  return out;
}

}  // namespace hemline::sim
