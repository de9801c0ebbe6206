#include "hemline/filter/filter.hpp"

#include <gtest/gtest.h>

#include "filter/listings.hpp"
#include "hemline/robot/model.hpp"
#include "hemline/sim/synthetic.hpp"
#include "test_util.hpp"

namespace hemline::filter {

using namespace hemline::robot;

namespace {

Eigen::Isometry3d random_pose(std::mt19937& rng, double spread) {
  std::uniform_real_distribution<double> U(-1, 1);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(U(rng), U(rng), U(rng), U(rng)).normalized().toRotationMatrix();
  X.translation() = spread * Eigen::Vector3d(U(rng), U(rng), U(rng));
  return X;
}

OrganizedCloud random_cloud(std::mt19937& rng, int w, int h) {
  std::uniform_real_distribution<float> U(-1, 1);
  OrganizedCloud c(w, h);
  c.enable_rgb(Rgb8{9, 9, 9});
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (rng() % 10 == 0) continue;  // NaN points
    // Spatially coherent like a depth image: a wavy surface plus noise.
    const float u =
        static_cast<float>(i % static_cast<std::size_t>(w)) / static_cast<float>(w) * 2 - 1;
    const float v =
        static_cast<float>(i / static_cast<std::size_t>(w)) / static_cast<float>(h) * 2 - 1;
    c.xyz()[i] = {u, v, 0.3F * std::sin(3 * u) + 0.1F * U(rng)};
  }
  return c;
}

// A random formula element over `groups` groups, as XML.
std::string random_formula(std::mt19937& rng, int groups, int depth) {
  const int k = depth <= 0 ? 0 : static_cast<int>(rng() % 5);
  if (k <= 1) {
    return to_message("<group id=\"G", rng() % groups, "\" part=\"",
                      (rng() % 2 ? "inner" : "outer"), "\"/>");
  }
  if (k == 2) return "<not>" + random_formula(rng, groups, depth - 1) + "</not>";
  const std::string tag = k == 3 ? "intersection" : "union";
  std::string s = "<" + tag + ">";
  const int n = 1 + static_cast<int>(rng() % 3);
  for (int i = 0; i < n; ++i) s += random_formula(rng, groups, depth - 1);
  return s + "</" + tag + ">";
}

}  // namespace

TEST(Filter, MatchesTheBruteForceOracleOnRandomScenes) {
  std::mt19937 rng(2024);
  const char* types[] = {"box", "ellipsoid", "cylinder", "capsule", "halfspace"};
  for (int trial = 0; trial < 40; ++trial) {
    SCOPED_TRACE(trial);
    const int G = 1 + static_cast<int>(rng() % 5);
    std::string xml = "<pointcloudfilter>";
    for (int g = 0; g < G; ++g)
      xml += to_message("<primitivegroup id=\"G", g, "\" regex=\"g", g, "_.*\" padding=\"",
                        (rng() % 3) * 0.01, "\"/>");
    const char* actions[] = {"<label value=\"5\">",
                             "<color r=\"1\" g=\"2\" b=\"3\">",
                             "<intensity value=\"2.5\">",
                             "<setpos x=\"9\" y=\"9\" z=\"9\">",
                             "<filterdepthimg value=\"-1\">",
                             "<invalidate>",
                             "<remove>"};
    const char* closes[] = {"</label>",          "</color>",      "</intensity>", "</setpos>",
                            "</filterdepthimg>", "</invalidate>", "</remove>"};
    const int na = 1 + static_cast<int>(rng() % 4);
    for (int a = 0; a < na; ++a) {
      const int k = static_cast<int>(rng() % 7);
      xml += actions[k];
      const int nf = 1 + static_cast<int>(rng() % 2);
      for (int f = 0; f < nf; ++f) xml += random_formula(rng, G, 3);
      xml += closes[k];
    }
    xml += "</pointcloudfilter>";
    const FilterConfig cfg = parse_filter_config(xml, "random.xml");
    std::vector<Primitive> prims;
    const int np = static_cast<int>(rng() % 12);
    for (int i = 0; i < np; ++i) {
      Primitive p;
      p.type = parse_primitive_type(types[rng() % 5]);
      p.X_world_primitive = random_pose(rng, 0.8);
      std::uniform_real_distribution<double> E(0.05, 0.9);
      p.extents = {E(rng), E(rng), E(rng)};
      if (p.type == PrimitiveType::kCapsule) {
        p.extents.y() = p.extents.x();
        p.extents.z() = p.extents.x() + E(rng);
      }
      p.description =
          rng() % 8 == 0 ? to_message("unmatched_", i) : to_message("g", rng() % G, "_", i);
      prims.push_back(p);
    }
    const bool organized = rng() % 3 != 0;
    OrganizedCloud a = random_cloud(rng, organized ? 97 : 5000, organized ? 61 : 1);
    OrganizedCloud b = a;
    DepthImage da(a.width(), a.height(), 1.0F), db = da;
    const FilterResult ra = apply_filter(cfg, prims, a, &da);
    const FilterResult rb = apply_filter_reference(cfg, prims, b, &db);
    ASSERT_EQ(a, b);
    ASSERT_EQ(da, db);
    ASSERT_EQ(ra.points_per_group, rb.points_per_group);
    for (std::size_t k = 0; k < ra.actions.size(); ++k)
      ASSERT_EQ(ra.actions[k].points, rb.actions[k].points);
    ASSERT_EQ(ra.unmatched_primitives, rb.unmatched_primitives);
    EXPECT_EQ(ra.output_points, a.size());
  }
}

TEST(Filter, SerialAndParallelAgree) {
  std::mt19937 rng(3);
  const FilterConfig cfg = parse_filter_config(
      "<pointcloudfilter><primitivegroup id=\"A\" regex=\"a.*\"/><label value=\"1\"><group "
      "id=\"A\" part=\"inner\"/></label></pointcloudfilter>",
      "m");
  std::vector<Primitive> prims;
  for (int i = 0; i < 50; ++i)
    prims.push_back(make_sphere(to_message("a", i), random_pose(rng, 1).translation(), 0.1));
  OrganizedCloud a = random_cloud(rng, 320, 240), b = a;
  apply_filter(cfg, prims, a, nullptr, {1});
  apply_filter(cfg, prims, b, nullptr, {2});
  EXPECT_EQ(a, b);
}

TEST(Filter, Listing41RemovesTabletopRobotAndOutsideOfWorkspace) {
  // The synthetic tabletop: table z = 0 (a thin tabletop box), a workspace box above it.
  const sim::SyntheticScene scene = sim::SyntheticScene::tabletop(0);
  Frame f = scene.render_frame(sim::SyntheticScene::default_camera());
  const FilterConfig cfg = parse_filter_config(kListing41, "4.1.xml");
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0, 0, 0);
  std::vector<Primitive> prims = {make_box("tabletop", X, {1.2, 1.2, 0.01})};
  X.translation() = Eigen::Vector3d(0, 0, 0.2);
  prims.push_back(make_box("workspace", X, {1.2, 1.2, 0.4}));
  // The blue box (the tall one) plays the robot's hand.
  const Primitive& hand = scene.objects[1].shape;
  prims.push_back(
      make_box("rh_palm", hand.X_world_primitive, hand.extents + Eigen::Vector3d::Constant(0.004)));
  const std::size_t before = f.cloud.count_valid();
  const FilterResult r = apply_filter(cfg, prims, f.cloud, &f.depth);
  EXPECT_FALSE(r.organized_output);
  EXPECT_TRUE(r.unmatched_primitives.empty());
  // What remains: the red box and the ball, every point above the table and inside the workspace.
  EXPECT_GT(f.cloud.size(), 1000u);
  EXPECT_LT(f.cloud.size(), before / 4);
  for (std::size_t i = 0; i < f.cloud.size(); ++i) {
    const auto& p = f.cloud.xyz()[i];
    ASSERT_GT(p.z(), 0.005F);
    ASSERT_FALSE(prims[2].contains(p.cast<double>()));
    const Rgb8 c = f.cloud.rgb()[i];
    ASSERT_TRUE(c.r > c.b) << "only the red box (and yellow ball) remain";
  }
}

TEST(Filter, FilterDepthImageWorksAfterRemove) {
  const FilterConfig cfg = parse_filter_config(R"(<pointcloudfilter>
  <primitivegroup id="Obj" regex="obj"/>
  <remove><group id="Obj" part="outer"/></remove>
  <filterdepthimg><group id="Obj" part="outer"/></filterdepthimg>
</pointcloudfilter>)",
                                               "m");
  const sim::SyntheticScene scene = sim::SyntheticScene::tabletop(1);
  Frame f = scene.render_frame(sim::SyntheticScene::default_camera());
  const Primitive& ball = scene.objects[2].shape;
  const std::vector<Primitive> prims = {
      make_sphere("obj", ball.X_world_primitive.translation(), 0.5 * ball.extents.x() + 0.002)};
  const FilterResult r = apply_filter(cfg, prims, f.cloud, &f.depth);
  // The depth image keeps exactly the ball's pixels; the cloud keeps exactly the ball's points.
  std::size_t finite = 0;
  for (float z : f.depth.pixels()) finite += std::isfinite(z) ? 1 : 0;
  EXPECT_EQ(finite, f.cloud.size());
  EXPECT_EQ(r.actions[0].points, r.actions[1].points);
  EXPECT_GT(finite, 500u);
}

TEST(Filter, InvalidateKeepsTheCloudOrganizedAndActionsFollowDocumentOrder) {
  const FilterConfig cfg = parse_filter_config(R"(<pointcloudfilter>
  <primitivegroup id="A" regex="a"/>
  <setpos x="10" y="10" z="10"><group id="A" part="inner"/></setpos>
  <label value="3"><group id="A" part="inner"/></label>
  <invalidate><group id="A" part="inner"/></invalidate>
</pointcloudfilter>)",
                                               "m");
  OrganizedCloud c(3, 2);
  c.xyz(0, 0) = {0, 0, 0};
  c.xyz(1, 1) = {5, 5, 5};
  const std::vector<Primitive> prims = {make_sphere("a", {0, 0, 0}, 0.1)};
  const FilterResult r = apply_filter(cfg, prims, c);
  EXPECT_TRUE(c.is_organized());
  EXPECT_FALSE(c.is_valid(0));  // moved, then invalidated; memberships came from the input
  EXPECT_EQ(c.label()[0], 3u);
  EXPECT_TRUE(c.is_valid(4));
  EXPECT_EQ(c.label()[4], 0u);
  EXPECT_EQ(r.actions[2].points, 1u);
  EXPECT_EQ(r.points_per_group[0], 1u);
}

TEST(Filter, OverlappingGroupsUnmatchedPrimitivesAndManyGroups) {
  const FilterConfig overlap = parse_filter_config(R"(<pointcloudfilter>
  <primitivegroup id="Robot" regex="r.*"/><primitivegroup id="Hand" regex="rh_.*"/>
  <remove><group id="Robot" part="inner"/></remove></pointcloudfilter>)",
                                                   "m");
  OrganizedCloud c(2, 2);
  c.xyz()[0] = {0, 0, 0};
  const OrganizedCloud before = c;
  const std::vector<Primitive> prims = {make_sphere("rh_palm", {0, 0, 0}, 1),
                                        make_sphere("table", {0, 0, 0}, 1)};
  EXPECT_INVALID(apply_filter(overlap, prims, c),
                 "primitive 'rh_palm' matches both group 'Robot' and group 'Hand'");
  EXPECT_EQ(c, before);  // nothing half-applied
  // 130 groups (ICL stops at 8): memberships span three 64-bit words.
  std::string xml = "<pointcloudfilter>";
  for (int g = 0; g < 130; ++g)
    xml += to_message("<primitivegroup id=\"G", g, "\" regex=\"p", g, "\"/>");
  xml += "<label value=\"9\"><group id=\"G129\" part=\"inner\"/></label></pointcloudfilter>";
  const FilterConfig many = parse_filter_config(xml, "many");
  std::vector<Primitive> ps = {make_sphere("p129", {0, 0, 0}, 0.5),
                               make_sphere("p3", {3, 3, 3}, 0.5),
                               make_sphere("other", {0, 0, 0}, 1)};
  const FilterResult r = apply_filter(many, ps, c);
  EXPECT_EQ(c.label()[0], 9u);
  EXPECT_EQ(r.points_per_group[129], 1u);
  EXPECT_EQ(r.unmatched_primitives, std::vector<std::string>{"other"});
}

TEST(Filter, BadInputIsRejectedBeforeAnythingChanges) {
  const FilterConfig cfg = parse_filter_config(
      "<pointcloudfilter><primitivegroup id=\"A\" regex=\"a\"/><filterdepthimg><group id=\"A\" "
      "part=\"inner\"/></filterdepthimg></pointcloudfilter>",
      "m");
  OrganizedCloud empty;
  EXPECT_INVALID(apply_filter(cfg, {}, empty), "the cloud is empty");
  OrganizedCloud c(4, 4);
  EXPECT_INVALID(apply_filter(cfg, {}, c), "needs the source depth image");
  DepthImage d(3, 4);
  EXPECT_INVALID(apply_filter(cfg, {}, c, &d), "depth image is 3 x 4 but the cloud is 4 x 4");
  Primitive bad = make_sphere("a", {0, 0, 0}, 1);
  bad.extents.x() = -1;
  DepthImage d4(4, 4);
  EXPECT_INVALID(apply_filter(cfg, std::vector<Primitive>{bad}, c, &d4), "primitive 'a': extents");
}

TEST(Filter, RobotSelfFilterRemovesTheArmFromARenderedCloud) {
  const RobotModel robot =
      RobotModel::from_urdf_file(std::string(HEMLINE_SOURCE_DIR) + "/data/robot/bimanual.urdf");
  auto q = robot.zero_positions();
  const auto prims = robot.collision_primitives(q);
  // Sample points on the surfaces of the robot's own primitives: all must go with padding 1 cm.
  std::mt19937 rng(5);
  OrganizedCloud c = OrganizedCloud::unorganized(20000);
  std::uniform_real_distribution<double> U(-0.5, 0.5);
  std::size_t k = 0;
  while (k < c.size()) {
    const auto& p = prims[rng() % prims.size()];
    const Eigen::Vector3d local(U(rng) * p.extents.x(), U(rng) * p.extents.y(),
                                U(rng) * p.extents.z());
    if (!p.contains_local(local)) continue;
    c.xyz()[k++] = (p.X_world_primitive * local).cast<float>();
  }
  const FilterConfig cfg = parse_filter_config(R"(<pointcloudfilter>
  <primitivegroup id="Robot" regex="rh_\w+|ra_\w+|lh_\w+|la_\w+|base_c0" padding="0.01"/>
  <remove><group id="Robot" part="inner"/></remove></pointcloudfilter>)",
                                               "m");
  const FilterResult r = apply_filter(cfg, prims, c);
  EXPECT_EQ(c.size(), 0u);
  EXPECT_EQ(r.actions[0].points, 20000u);
}

}  // namespace hemline::filter
