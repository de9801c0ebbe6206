#include "hemline/sim/render.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <random>

using namespace hemline;
using namespace hemline::sim;

namespace {

Camera test_camera(int w = 160, int h = 120) {
  return Camera(Intrinsics::from_fov(w, h, 57, 43), Pose("world", "camera"));
}

// Brute-force oracle: nearest ray–triangle intersection depth at every pixel.
DepthImage ray_cast(const RenderScene& scene, const Camera& cam) {
  const Intrinsics& K = cam.intrinsics();
  DepthImage d(K.width, K.height, std::nanf(""));
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d dir((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1);
      double best = INFINITY;
      for (const auto& m : scene.meshes)
        for (const auto& t : m.triangles) {
          const Eigen::Vector3d a = m.vertices[t[0]].cast<double>();
          const Eigen::Vector3d e1 = m.vertices[t[1]].cast<double>() - a;
          const Eigen::Vector3d e2 = m.vertices[t[2]].cast<double>() - a;
          const Eigen::Vector3d n = e1.cross(e2);
          const double den = n.dot(dir);
          if (std::abs(den) < 1e-15) continue;
          const double z = n.dot(a) / den;
          const Eigen::Vector3d p = z * dir - a;
          // Barycentric inside test.
          const double d00 = e1.dot(e1), d01 = e1.dot(e2), d11 = e2.dot(e2);
          const double d20 = p.dot(e1), d21 = p.dot(e2), det = d00 * d11 - d01 * d01;
          const double b1 = (d11 * d20 - d01 * d21) / det, b2 = (d00 * d21 - d01 * d20) / det;
          if (b1 < 0 || b2 < 0 || b1 + b2 > 1 || z < 0.02) continue;
          best = std::min(best, z);
        }
      if (std::isfinite(best)) d(u, v) = static_cast<float>(best);
    }
  return d;
}

RenderScene random_triangles(std::uint32_t seed, int n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  RenderMesh m;
  m.name = "random";
  for (int t = 0; t < n; ++t) {
    const Eigen::Vector3d c(0.5 * U(rng), 0.4 * U(rng), 1.5 + 0.8 * U(rng));
    for (int k = 0; k < 3; ++k)
      m.vertices.push_back((c + 0.25 * Eigen::Vector3d(U(rng), U(rng), U(rng))).cast<float>());
    m.triangles.emplace_back(3 * t, 3 * t + 1, 3 * t + 2);
  }
  RenderScene s;
  s.meshes.push_back(m);
  return s;
}

}  // namespace

TEST(Render, DepthMatchesBruteForceRayCasting) {
  const Camera cam = test_camera();
  for (std::uint32_t seed = 0; seed < 4; ++seed) {
    const RenderScene scene = random_triangles(seed, 60);
    const RenderResult r = render(scene, cam, 2);
    const DepthImage oracle = ray_cast(scene, cam);
    int both = 0, only_one = 0, close = 0;
    for (std::size_t i = 0; i < oracle.size(); ++i) {
      const bool a = std::isfinite(r.depth.pixels()[i]), b = std::isfinite(oracle.pixels()[i]);
      if (a && b) {
        ++both;
        close += std::abs(r.depth.pixels()[i] - oracle.pixels()[i]) < 1e-4;
      } else if (a != b) {
        ++only_one;
      }
    }
    ASSERT_GT(both, 2000);
    // Coverage differs only on exact triangle edges; depth differs only where the nearest of
    // two triangles changes within a pixel (intersections, silhouettes).
    EXPECT_LT(only_one, both / 200) << "seed " << seed;
    EXPECT_GT(close, both * 0.995) << "seed " << seed;
    // The depth-only pass agrees with the full pass.
    const DepthImage d = render_depth(scene, cam, 1);
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (std::isfinite(d.pixels()[i])) {
        EXPECT_NEAR(d.pixels()[i], r.depth.pixels()[i], 1e-4);
      }
    }
  }
}

TEST(Render, ThreadCountDoesNotChangeTheImage) {
  const RenderScene scene = random_triangles(7, 200);
  const Camera cam = test_camera(320, 240);
  const RenderResult a = render(scene, cam, 1), b = render(scene, cam, 3);
  EXPECT_EQ(a.object_id, b.object_id);
  EXPECT_EQ(a.color, b.color);
  for (std::size_t i = 0; i < a.depth.size(); ++i)
    EXPECT_EQ(std::isfinite(a.depth.pixels()[i]), std::isfinite(b.depth.pixels()[i]));
}

TEST(Render, TessellatedSphereMatchesTheAnalyticSurface) {
  const Camera cam = test_camera();
  const SphereShape s{Eigen::Vector3d(0.05, -0.02, 1.0), 0.2};
  RenderScene scene;
  scene.meshes.push_back(render_mesh(shape_mesh(s, 96), "ball", 3));
  const RenderResult r = render(scene, cam, 2);
  int hits = 0;
  for (int v = 0; v < r.depth.height(); ++v)
    for (int u = 0; u < r.depth.width(); ++u) {
      const Eigen::Vector3d d = cam.ray(u, v);
      const double b = d.dot(s.center), c = s.center.squaredNorm() - s.radius * s.radius;
      const double disc = b * b - c;
      if (disc < 0.3 * 0.3 * s.radius * s.radius) continue;  // away from the silhouette
      const double z = (b - std::sqrt(disc)) * d.z();
      ASSERT_TRUE(std::isfinite(r.depth(u, v))) << u << "," << v;
      // Chord error of 96 slices, r (1 − cos(π/96)) ≈ 1.1e-4 m along the normal, more along a
      // slanted ray (cos of the incidence angle = √disc / r).
      EXPECT_NEAR(r.depth(u, v), z, 2.5e-4 * s.radius / std::sqrt(disc));
      EXPECT_EQ(r.object_id(u, v), 3U);
      const Eigen::Vector3f n = r.normal(u, v);
      EXPECT_LT(n.cast<double>().dot(d), 0);  // faces the camera
      ++hits;
    }
  EXPECT_GT(hits, 1000);
}

TEST(Render, PlaneCrossingTheNearPlaneIsClippedNotDropped) {
  // Camera 0.3 m above a floor, looking 30° down: the floor quad passes behind the camera.
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(-M_PI / 2 - M_PI / 6, Eigen::Vector3d::UnitX())).toRotationMatrix();
  const Camera cam(Intrinsics::from_fov(160, 120, 57, 43),
                   Pose::from_rotation_translation("world", "camera", R, {0, 0, 0.3}));
  RenderScene scene;
  scene.meshes.push_back(render_mesh(shape_mesh(PlaneShape{}, 8, 5.0), "floor", 1));
  const RenderResult r = render(scene, cam, 2);
  int checked = 0;
  for (int v = 0; v < 120; ++v)
    for (int u = 0; u < 160; ++u) {
      const Eigen::Vector3d d = cam.X_world_camera().isometry().linear() * cam.ray(u, v);
      if (d.z() > -0.05) continue;  // rays that do not meet the floor within the quad
      const double t = 0.3 / -d.z();
      if ((cam.X_world_camera().translation() + t * d).head<2>().cwiseAbs().maxCoeff() > 4.9)
        continue;
      ASSERT_TRUE(std::isfinite(r.depth(u, v))) << u << "," << v;
      EXPECT_NEAR(r.depth(u, v), t * cam.ray(u, v).z(), 1e-4);
      ++checked;
    }
  EXPECT_GT(checked, 5000);
}

TEST(Render, ShapeMeshesAreClosedAndCoverTheirShapes) {
  const std::vector<Shape> shapes{
      SphereShape{}, EllipsoidShape{}, CapsuleShape{{0, 0, 0}, {0.1, 0.2, 0.3}, 0.02},
      CylinderShape{{0, 0, 0}, {0, 0.2, 0.1}, 0.03},
      BoxShape{Eigen::Isometry3d(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY())),
               {0.1, 0.2, 0.3}}};
  for (const Shape& s : shapes) {
    const TriangleMesh m = shape_mesh(s, 32);
    m.validate("test");
    for (const auto& v : m.vertices) EXPECT_NEAR(closest_surface_point(s, v).distance, 0.0, 1e-9);
    // Closed: every edge is shared by exactly two triangles.
    std::map<std::pair<int, int>, int> edges;
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k)
        ++edges[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
    for (const auto& [e, n] : edges) EXPECT_EQ(n, 2);
  }
  EXPECT_THROW(shape_mesh(SphereShape{}, 3), InvalidArgument);
  EXPECT_THROW(shape_mesh(SphereShape{{0, 0, 0}, -1}), InvalidArgument);
}

TEST(Render, TexturesAndLabels) {
  Texture stripes;
  stripes.kind = TextureKind::Stripes;
  stripes.scale = 0.1;
  EXPECT_EQ(texture_color(stripes, {0.01, 0, 0}), stripes.color);
  EXPECT_EQ(texture_color(stripes, {0.06, 0, 0}), stripes.color2);
  Texture patches;
  patches.kind = TextureKind::Patches;
  EXPECT_EQ(texture_color(patches, {0.01, 0.01, 0}), texture_color(patches, {0.02, 0.03, 0}));
  std::set<std::uint32_t> colours;
  for (int i = 0; i < 50; ++i) {
    const Rgb8 c = texture_color(patches, {0.05 * i + 0.01, 0.01, 0});
    colours.insert(c.r << 16 | c.g << 8 | c.b);
  }
  EXPECT_GE(colours.size(), 5U);
  EXPECT_EQ(texture_kind("patches"), TextureKind::Patches);
  EXPECT_THROW(texture_kind("plaid"), InvalidArgument);

  RenderMesh m = render_mesh(
      shape_mesh(BoxShape{Eigen::Isometry3d(Eigen::Translation3d(0, 0, 1)), {0.2, 0.2, 0.01}}),
      "card", 9);
  m.element_ids.assign(m.vertices.size(), 0);
  for (std::size_t i = 0; i < m.vertices.size(); ++i) m.element_ids[i] = 100 + i;
  RenderScene scene;
  scene.meshes.push_back(m);
  const RenderResult r = render(scene, test_camera(), 1);
  EXPECT_EQ(r.object_id(80, 60), 9U);
  EXPECT_GE(r.element_id(80, 60), 100U);
  EXPECT_EQ(r.object_id(0, 0), 0U);
  EXPECT_EQ(r.color(0, 0), (Rgb8{0, 0, 0}));

  scene.meshes[0].object_id = 0;
  EXPECT_THROW(render(scene, test_camera()), InvalidArgument);
  scene.meshes[0].object_id = 1;
  scene.meshes[0].triangles.emplace_back(0, 1, 999);
  EXPECT_THROW(render(scene, test_camera()), InvalidArgument);
  scene.meshes[0].triangles.pop_back();
  scene.meshes[0].vertices[0].x() = NAN;
  EXPECT_THROW(render(scene, test_camera()), InvalidArgument);
}

TEST(Render, ClosedOrientationOfShapeMeshes) {
  auto orientation = [](const TriangleMesh& m) {
    const RenderMesh r = render_mesh(m, "m", 1);
    EXPECT_EQ(r.closed, closed_orientation(r.vertices, r.triangles));
    return r.closed;
  };
  // Spheres, ellipsoids, capsules and cylinders are wound counter-clockwise seen from outside;
  // boxes (shape_mesh's face table) clockwise. Both are closed.
  EXPECT_EQ(orientation(shape_mesh(SphereShape{}, 24)), 1);
  EXPECT_EQ(orientation(shape_mesh(
                EllipsoidShape{{0, 0, 1}, Eigen::Matrix3d::Identity(), {0.1, 0.2, 0.3}})),
            1);
  EXPECT_EQ(orientation(shape_mesh(CapsuleShape{{0, 0, 0}, {0.1, 0.2, 0.3}, 0.02})), 1);
  const int cylinder = orientation(shape_mesh(CylinderShape{{0, 0, 0}, {0, 0.2, 0.1}, 0.03}));
  EXPECT_NE(cylinder, 0);
  EXPECT_EQ(orientation(shape_mesh(BoxShape{})), -1);
  EXPECT_EQ(orientation(shape_mesh(PlaneShape{})), 0);  // open

  TriangleMesh sphere = shape_mesh(SphereShape{}, 12);
  TriangleMesh flipped = sphere;
  for (auto& t : flipped.triangles) std::swap(t[1], t[2]);
  EXPECT_EQ(orientation(flipped), -1);
  TriangleMesh holed = sphere;
  holed.triangles.pop_back();
  EXPECT_EQ(orientation(holed), 0);  // an edge without its reverse
  TriangleMesh twice = sphere;
  twice.triangles.push_back(sphere.triangles.front());
  EXPECT_EQ(orientation(twice), 0);  // an edge used twice in one direction
  // Two components: the same winding keeps it, opposite windings make it 0.
  auto joined = [](const TriangleMesh& a, const TriangleMesh& b) {
    TriangleMesh m = a;
    const int base = static_cast<int>(m.vertices.size());
    for (const auto& v : b.vertices) m.vertices.push_back(v + Eigen::Vector3d(3, 0, 0));
    for (const auto& t : b.triangles) m.triangles.emplace_back(t + Eigen::Vector3i::Constant(base));
    return m;
  };
  EXPECT_EQ(orientation(joined(sphere, sphere)), 1);
  EXPECT_EQ(orientation(joined(sphere, flipped)), 0);
  // Closed but enclosing no volume: two back-to-back triangles.
  TriangleMesh flat;
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  flat.triangles = {{0, 1, 2}, {0, 2, 1}};
  EXPECT_EQ(orientation(flat), 0);
  EXPECT_EQ(closed_orientation({}, {}), 0);
  EXPECT_EQ(closed_orientation(render_mesh(sphere, "s", 1).vertices, {{0, 1, 999}}), 0);

  RenderScene scene;
  scene.meshes.push_back(render_mesh(sphere, "s", 1));
  scene.meshes[0].closed = 2;
  EXPECT_THROW(render(scene, test_camera()), InvalidArgument);
}

// Back-face culling of closed meshes leaves every channel of the image unchanged, bit for bit —
// including a mesh cut by the near plane and a camera inside a closed mesh, where it must not
// cull — and a wrongly declared winding shows that triangles are skipped.
TEST(Render, BackFaceCullingDoesNotChangeTheImage) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  RenderScene scene;
  for (int i = 0; i < 12; ++i) {
    const Eigen::Vector3d c(0.4 * U(rng), 0.3 * U(rng), 1.2 + 0.4 * U(rng));
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(3 * U(rng), Eigen::Vector3d(U(rng), U(rng), 1).normalized())
            .toRotationMatrix();
    const Shape s =
        i % 3 == 0 ? Shape(SphereShape{c, 0.05 + 0.05 * std::abs(U(rng))})
        : i % 3 == 1
            ? Shape(BoxShape{Eigen::Isometry3d(Eigen::Translation3d(c) * Eigen::Isometry3d(R)),
                             {0.08, 0.05, 0.03}})
            : Shape(EllipsoidShape{c, R, {0.1, 0.04, 0.06}});
    scene.meshes.push_back(render_mesh(shape_mesh(s, 20), "shape", i + 1));
    ASSERT_NE(scene.meshes.back().closed, 0);
  }
  // A ball around the camera (seen from inside) and one cut by the near plane.
  scene.meshes.push_back(render_mesh(shape_mesh(SphereShape{{0, 0, 0.5}, 3.0}, 24), "room", 20));
  scene.meshes.push_back(
      render_mesh(shape_mesh(SphereShape{{0.05, 0, 0.03}, 0.04}, 24), "near", 21));
  RenderScene two_sided = scene;
  for (auto& m : two_sided.meshes) m.closed = 0;
  const Camera cam = test_camera(320, 240);
  const RenderResult a = render(scene, cam, 2), b = render(two_sided, cam, 2);
  EXPECT_EQ(a.object_id, b.object_id);
  EXPECT_EQ(a.color, b.color);
  EXPECT_EQ(a.element_id, b.element_id);
  EXPECT_EQ(0, std::memcmp(a.depth.data(), b.depth.data(), a.depth.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(a.normal.data(), b.normal.data(), a.normal.size() * 12));
  int room = 0, near = 0;
  for (std::size_t i = 0; i < a.object_id.size(); ++i) {
    room += a.object_id.pixels()[i] == 20;
    near += a.object_id.pixels()[i] == 21;
  }
  EXPECT_GT(room, 1000);  // the inside of the ball is seen
  EXPECT_GT(near, 1000);  // the inside of the cut ball is seen

  // Declared the wrong way, a ball in front of the camera shows its far side.
  RenderScene wrong;
  wrong.meshes.push_back(render_mesh(shape_mesh(SphereShape{{0, 0, 1.0}, 0.2}, 24), "ball", 1));
  const float front = render(wrong, cam, 1).depth(160, 120);
  wrong.meshes[0].closed = -wrong.meshes[0].closed;
  const float back = render(wrong, cam, 1).depth(160, 120);
  EXPECT_NEAR(front, 0.8, 1e-3);
  EXPECT_NEAR(back, 1.2, 1e-3);
}

TEST(Render, NormalsAreAChannelOnRequest) {
  const RenderScene scene = random_triangles(5, 100);
  const Camera cam = test_camera();
  const RenderResult all = render(scene, cam, 2);
  RenderResult some = all;
  render(scene, cam, some, 2, RenderChannels{false});
  EXPECT_EQ(some.normal.size(), 0U);
  EXPECT_EQ(all.normal.size(), all.depth.size());
  EXPECT_EQ(some.object_id, all.object_id);
  EXPECT_EQ(some.color, all.color);
  EXPECT_EQ(0, std::memcmp(some.depth.data(), all.depth.data(), all.depth.size() * sizeof(float)));
}

// Every pixel of two patch-textured walls (different seeds, side by side) has the colour of the
// texture at its surface point, shaded — the shading pass reuses a neighbour's patch colour only
// for the same mesh and cell.
TEST(Render, PatchColoursAreThoseOfThePixelsSurfacePoints) {
  RenderScene scene;
  for (int k = 0; k < 2; ++k) {
    Texture t;
    t.kind = TextureKind::Patches;
    t.scale = 0.01 + 0.02 * k;
    t.seed = 7 + k;
    const double x = k == 0 ? -0.26 : 0.26;
    scene.meshes.push_back(render_mesh(
        shape_mesh(BoxShape{Eigen::Isometry3d(Eigen::Translation3d(x, 0, 1)), {0.25, 0.3, 0.001}}),
        "wall", 1 + k, t));
  }
  const Camera cam = test_camera(320, 240);
  const RenderResult r = render(scene, cam, 2);
  int checked = 0, wrong = 0;
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 320; ++u) {
      const std::uint32_t id = r.object_id(u, v);
      if (id == 0) continue;
      const Eigen::Vector3d p = cam.ray(u, v) / cam.ray(u, v).z() * r.depth(u, v);
      const Rgb8 a = texture_color(scene.meshes[id - 1].texture, p);
      const float shade = 0.3F + 0.7F * r.incidence(u, v);
      const Rgb8 c = r.color(u, v);
      ++checked;
      wrong += std::abs(c.r - static_cast<int>(a.r * shade + 0.5F)) > 1 ||
               std::abs(c.g - static_cast<int>(a.g * shade + 0.5F)) > 1 ||
               std::abs(c.b - static_cast<int>(a.b * shade + 0.5F)) > 1;
    }
  EXPECT_GT(checked, 40000);
  // Pixels whose point lies within rounding of a cell's border may differ.
  EXPECT_LT(wrong, checked / 100) << wrong << " of " << checked;
}
