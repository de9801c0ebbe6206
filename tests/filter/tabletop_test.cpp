#include "hemline/filter/tabletop.hpp"

#include <gtest/gtest.h>

#include "hemline/filter/filter.hpp"
#include "hemline/io/pcd.hpp"
#include "hemline/sim/synthetic.hpp"
#include "test_util.hpp"

namespace hemline::filter {

using namespace hemline::robot;

namespace {
const char* kExample1 = R"(<pointcloudfilter>
  <primitivegroup id="Tabletop" regex="tabletop"/>
  <primitivegroup id="Workspace" regex="workspace"/>
  <remove><group id="Tabletop" part="inner"/><group id="Workspace" part="outer"/></remove>
</pointcloudfilter>)";

struct PR {
  double precision, recall;
  std::size_t removed, truth;
};

// Precision/recall of removal against labels: a valid point should be removed iff label < 10.
PR evaluate(const OrganizedCloud& in, const Tabletop& t) {
  OrganizedCloud c = in;
  c.enable_intensity(0.0F);
  for (std::size_t i = 0; i < c.size(); ++i)
    c.intensity()[i] = static_cast<float>(i);  // remember indices
  const FilterConfig cfg = parse_filter_config(kExample1, "example1");
  const std::vector<Primitive> prims = {t.tabletop, t.workspace};
  apply_filter(cfg, prims, c);
  std::vector<std::uint8_t> kept(in.size(), 0);
  for (float f : c.intensity()) kept[static_cast<std::size_t>(f)] = 1;
  std::size_t tp = 0, removed = 0, truth = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (!in.is_valid(i)) continue;
    const bool should = in.label()[i] < 10, did = !kept[i];
    tp += should && did;
    removed += did;
    truth += should;
  }
  return {static_cast<double>(tp) / static_cast<double>(removed),
          static_cast<double>(tp) / static_cast<double>(truth), removed, truth};
}
}  // namespace

TEST(Tabletop, SyntheticSceneKeepsExactlyTheObjects) {
  const sim::SyntheticScene scene = sim::SyntheticScene::tabletop(4);
  Frame f = scene.render_frame(sim::SyntheticScene::default_camera());
  // Label the truth: table points (z ≈ 0) 1, object points 20.
  f.cloud.enable_label();
  for (std::size_t i = 0; i < f.cloud.size(); ++i)
    if (f.cloud.is_valid(i))
      f.cloud.label()[i] =
          std::abs(f.cloud.xyz()[i].z()) < 1e-3 ? 1 : (f.cloud.xyz()[i].z() < -0.5 ? 0 : 20);
  TabletopOptions o;
  o.table_half_thickness_m = 0.005;
  const Tabletop t = tabletop_from_plane(
      f.cloud, sim::SyntheticScene::default_camera().X_world_camera().translation(), o);
  ASSERT_TRUE(t.found);
  EXPECT_GT(t.fit.plane.normal.z(), 0.9999);
  EXPECT_NEAR(t.fit.plane.d, 0.0, 1e-4);  // float cloud
  const PR pr = evaluate(f.cloud, t);
  EXPECT_GT(pr.precision, 0.99);
  EXPECT_GT(pr.recall, 0.99);
}

TEST(Tabletop, MosdLabelledKinectScenes) {
  HEMLINE_REQUIRE_SHARED_DATA(data);
  // Camera frame: the camera looks along +z, so "up" (towards the camera) is −z.
  for (const char* name : {"mosd_test0", "mosd_test45"}) {
    SCOPED_TRACE(name);
    const OrganizedCloud c =
        io::read_pcd(data / "mosd-labeled-tabletop" / (std::string(name) + ".pcd"));
    const Tabletop t = tabletop_from_plane(c, -Eigen::Vector3d::UnitZ());
    ASSERT_TRUE(t.found);
    const PR pr = evaluate(c, t);
    std::printf(
        "%s: plane n = (%.4f %.4f %.4f), d = %.4f, inliers %zu, rms %.2f mm; removal precision "
        "%.4f recall %.4f (%zu removed, %zu table points)\n",
        name, t.fit.plane.normal.x(), t.fit.plane.normal.y(), t.fit.plane.normal.z(), t.fit.plane.d,
        t.fit.inliers, t.fit.rms_m * 1e3, pr.precision, pr.recall, pr.removed, pr.truth);
    EXPECT_GT(pr.precision, 0.98);
    EXPECT_GT(pr.recall, 0.98);
  }
}

}  // namespace hemline::filter
