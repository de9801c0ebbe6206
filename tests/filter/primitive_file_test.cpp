#include "hemline/filter/primitive_file.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "test_util.hpp"

namespace hemline::filter {

using namespace hemline::robot;

namespace {
Eigen::Isometry3d pose(const Eigen::Vector3d& t, double angle = 0,
                       const Eigen::Vector3d& axis = Eigen::Vector3d::UnitZ()) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  X.translation() = t;
  return X;
}
}  // namespace

TEST(PrimitiveFile, ReadsJsonAndXmlFiles) {
  const auto dir = test::temp_dir("prim");
  const std::vector<Primitive> ps = {make_box("workspace", pose({0, 0, 0.2}, 0.3), {1, 2, 0.4}),
                                     make_capsule("ra_x", pose({1, 0, 0}), 0.05, 0.3)};
  write_primitives_json(dir / "p.json", ps);
  const auto back = read_primitives(dir / "p.json");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].type, PrimitiveType::kCapsule);
  EXPECT_NEAR((back[0].X_world_primitive.matrix() - ps[0].X_world_primitive.matrix()).norm(), 0,
              1e-12);
  std::ofstream(dir / "p.xml") << "<primitives>\n  <primitive type=\"sphere\" description=\"head\" "
                                  "position=\"0 0 1\" extents=\"0.2 0.2 0.2\"/>\n</primitives>\n";
  const auto x = read_primitives(dir / "p.xml");
  ASSERT_EQ(x.size(), 1u);
  EXPECT_TRUE(x[0].contains({0, 0, 1.09}));
  std::ofstream(dir / "bad.xml") << "<primitives>\n  <primitive type=\"box\" description=\"a\" "
                                    "position=\"0 0\" extents=\"1 1 1\"/>\n</primitives>\n";
  EXPECT_INVALID(read_primitives(dir / "bad.xml"),
                 "line 2, column 3: <primitive> position=\"0 0\" must hold 3 finite numbers");
  std::ofstream(dir / "bad2.xml")
      << "<primitives><primitive type=\"box\" description=\"a\" position=\"0 0 0\" extents=\"1 1 "
         "1\" color=\"red\"/></primitives>";
  EXPECT_INVALID(read_primitives(dir / "bad2.xml"), "unknown attribute 'color'");
  std::ofstream(dir / "bad.json")
      << R"({"primitives": [{"type": "box", "description": "a", "position": [0, 0, 0], "extents": [1, -1, 1]}]})";
  EXPECT_INVALID(read_primitives(dir / "bad.json"), "primitives[0]: primitive 'a': extents");
  std::filesystem::remove_all(dir);
}

}  // namespace hemline::filter
