#include "hemline/sim/cloth.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "hemline/io/obj.hpp"
#include "test_util.hpp"

namespace hemline::sim {
namespace {

// A flat w × h sheet in the xy-plane, spacing s, alternating diagonals.
TriangleMesh sheet(double w, double h, double s,
                   const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity()) {
  TriangleMesh m;
  const int nx = static_cast<int>(std::round(w / s)), ny = static_cast<int>(std::round(h / s));
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      m.vertices.push_back(pose * Vec3(i * s - w / 2, j * s - h / 2, 0));
  auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if ((i + j) % 2) {
        m.triangles.emplace_back(id(i, j), id(i + 1, j), id(i + 1, j + 1));
        m.triangles.emplace_back(id(i, j), id(i + 1, j + 1), id(i, j + 1));
      } else {
        m.triangles.emplace_back(id(i, j), id(i + 1, j), id(i, j + 1));
        m.triangles.emplace_back(id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
      }
    }
  return m;
}

TEST(Cloth, DihedralGradientMatchesCentralDifferences) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0, 1);
  for (int trial = 0; trial < 50; ++trial) {
    Vec3 x[4];
    for (auto& p : x) p = Vec3(g(rng), g(rng), g(rng));
    Vec3 grad[4];
    Cloth::dihedral(x[0], x[1], x[2], x[3], grad);
    for (int v = 0; v < 4; ++v)
      for (int k = 0; k < 3; ++k) {
        const double eps = 1e-6;
        Vec3 xp[4] = {x[0], x[1], x[2], x[3]}, xm[4] = {x[0], x[1], x[2], x[3]};
        xp[v][k] += eps;
        xm[v][k] -= eps;
        const double fd = std::remainder(Cloth::dihedral(xp[0], xp[1], xp[2], xp[3], nullptr) -
                                             Cloth::dihedral(xm[0], xm[1], xm[2], xm[3], nullptr),
                                         2 * std::numbers::pi) /
                          (2 * eps);
        EXPECT_NEAR(grad[v][k], fd, 1e-5 * (1 + std::abs(fd))) << trial << " " << v << " " << k;
      }
  }
}

TEST(Cloth, IsometricBendingAgreesWithTheDihedralEnergyForSmallBends) {
  // One hinge of two triangles, flat at rest; fold it by a small angle about the shared edge.
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {0.02, 0, 0}, {0.012, 0.017, 0}, {0.009, -0.015, 0}};
  m.triangles = {{0, 1, 2}, {1, 0, 3}};
  ClothMaterial mat = knit_material();
  Cloth c(m, mat);
  ASSERT_EQ(c.hinges().size(), 1u);
  const auto& h = c.hinges()[0];
  ASSERT_TRUE(h.flat);
  double sum = 0, rest = 0;
  for (int k = 0; k < 4; ++k) {
    sum += h.K[k];
    rest += (h.K[k] * m.vertices[h.v[k]]).norm();
  }
  EXPECT_NEAR(sum, 0, 1e-12);  // translation invariant
  const Vec3 flat_c = h.K[0] * m.vertices[h.v[0]] + h.K[1] * m.vertices[h.v[1]] +
                      h.K[2] * m.vertices[h.v[2]] + h.K[3] * m.vertices[h.v[3]];
  EXPECT_LT(flat_c.norm(), 1e-14);  // zero on the flat rest shape
  // Fold vertex 3 by 0.05 rad about the x axis (the shared edge).
  const double a = 0.05;
  const Vec3 x3(0.009, -0.015 * std::cos(a), -0.015 * std::sin(a));
  const Vec3 folded = h.K[0] * m.vertices[h.v[0]] + h.K[1] * m.vertices[h.v[1]] +
                      h.K[2] * m.vertices[h.v[2]] + h.K[3] * m.vertices[h.v[3]] +
                      h.K[h.v[0] == 3 ? 0 : 1] * (x3 - m.vertices[3]);
  const double e_iso = 0.5 * folded.squaredNorm() / h.compliance;
  const double A = 0.5 * 0.02 * 0.017 + 0.5 * 0.02 * 0.015;
  const double e_dihedral = 0.5 * mat.bend_stiffness * 3 * 0.02 * 0.02 / A * a * a;
  EXPECT_NEAR(e_iso / e_dihedral, 1.0, 0.05);
}

TEST(Cloth, HangingClothConvergesWithStrainUnderTheLimit) {
  Eigen::Isometry3d upright = Eigen::Isometry3d::Identity();
  upright.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitX()).toRotationMatrix();
  const TriangleMesh m = sheet(0.3, 0.3, 0.02, upright);  // in the xz-plane
  ClothMaterial mat = knit_material();
  Cloth c(m, mat);
  double top = -1e9;
  for (const auto& v : m.vertices) top = std::max(top, v.z());
  for (int i = 0; i < static_cast<int>(m.vertices.size()); ++i)
    if (m.vertices[i].z() > top - 1e-9) c.set_pinned(i, true);
  StepReport r;
  for (int s = 0; s < 240 * 4; ++s) r = c.step(1.0 / 240);
  double vmax = 0;
  for (const auto& v : c.velocities()) vmax = std::max(vmax, v.norm());
  EXPECT_TRUE(r.finite);
  EXPECT_LT(vmax, 2e-3);
  EXPECT_LE(c.max_strain(), mat.max_strain + 1e-9);
  // Membrane estimate at the top: tension ρ g H per width over stiffness Y (corners concentrate).
  const double strain = mat.density * 9.81 * 0.3 / mat.stretch_stiffness;
  EXPECT_GT(c.max_strain(), 0.8 * strain);
  EXPECT_LT(c.max_strain(), 3 * strain);
}

// A 6 × 6 cm patch resting on a plane tilted by `angle` about y; returns how far it moved in 1 s.
double slide(double angle_deg, double mu) {
  const double a = angle_deg * std::numbers::pi / 180;
  Eigen::Isometry3d tilt = Eigen::Isometry3d::Identity();
  tilt.linear() = Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix();
  ClothMaterial mat = woven_material();
  mat.friction_static = mu;
  mat.friction_kinetic = mu;
  mat.damping = 0;
  const Vec3 n = tilt.linear() * Vec3::UnitZ();
  tilt.translation() = n * mat.thickness;  // resting exactly at the contact margin
  Cloth c(sheet(0.06, 0.06, 0.01, tilt), mat);
  c.add_collider(PlaneShape{n, 0});
  Vec3 start = Vec3::Zero();
  for (const auto& p : c.positions()) start += p;
  for (int s = 0; s < 240; ++s) c.step(1.0 / 240);
  Vec3 end = Vec3::Zero();
  for (const auto& p : c.positions()) end += p;
  return (end - start).norm() / static_cast<double>(c.positions().size());
}

TEST(Cloth, InclineSticksBelowAtanMuAndSlidesAbove) {
  const double mu = 0.5;  // atan 0.5 = 26.57°
  EXPECT_LT(slide(20, mu), 1e-4);
  EXPECT_LT(slide(26, mu), 1e-4);
  EXPECT_GT(slide(27.5, mu), 0.01);
  EXPECT_GT(slide(35, mu), 0.3);  // (sin − μ cos) g t² / 2 = 0.71 m without damping
}

TEST(Cloth, EnergyDoesNotGrowWhenDroppedOnASphere) {
  Eigen::Isometry3d above = Eigen::Isometry3d::Identity();
  above.translation() = Vec3(0.01, 0.02, 0.15);
  ClothOptions fine;
  fine.substeps = 32;
  Cloth c(sheet(0.3, 0.3, 0.02, above), knit_material(), fine);
  c.add_collider(SphereShape{Vec3::Zero(), 0.1});
  c.add_collider(PlaneShape{Vec3::UnitZ(), -0.1});
  // Energy never rises above its running minimum (beyond 1e-5 of E(0)). With 32 substeps per
  // 1/240 s step; at 8 substeps the stretch energy ½ C²/α of constraints that one XPBD iteration
  // has not resolved yet shows as a transient of a few % at impact (docs/sim.md).
  const double E0 = c.energy();
  double lowest = E0;
  int contacts = 0;
  for (int s = 0; s < 240 * 2; ++s) {
    const auto r = c.step(1.0 / 240);
    contacts += r.contacts;
    EXPECT_LE(c.energy(), lowest + 1e-5 * E0) << "step " << s;
    lowest = std::min(lowest, c.energy());
  }
  EXPECT_LT(c.energy(), 0.5 * E0);  // the fall's energy is dissipated
  EXPECT_GT(contacts, 0);
  for (const auto& p : c.positions()) {
    EXPECT_GT(p.norm(), 0.1);       // nothing inside the sphere
    EXPECT_GT(p.z(), -0.1 + 1e-3);  // nor below the table
  }
}

TEST(Cloth, SameInputsGiveBitIdenticalStates) {
  auto run = [] {
    Eigen::Isometry3d above = Eigen::Isometry3d::Identity();
    above.translation() = Vec3(0, 0, 0.12);
    Cloth c(sheet(0.2, 0.2, 0.02, above), knit_material());
    c.add_collider(EllipsoidShape{});
    for (int s = 0; s < 120; ++s) c.step(1.0 / 240);
    return c.positions();
  };
  EXPECT_EQ(run(), run());
}

// Two mesh components: one sheet on the table, one dropped onto it.
TEST(Cloth, SelfCollisionKeepsTwoLayersApart) {
  const double d = self_collision_distance_for(sheet(0.2, 0.2, 0.02));
  // Right isosceles triangles with 2 cm legs: circumradius = half the hypotenuse.
  EXPECT_NEAR(d, 1.05 * 0.02 * std::sqrt(2.0) / 2, 1e-12);
  for (const bool on : {false, true}) {
    Eigen::Isometry3d low = Eigen::Isometry3d::Identity(), high = low;
    low.translation() = Vec3(0, 0, 0.004);
    high.translation() = Vec3(0.03, 0.0, 0.06);
    TriangleMesh m = sheet(0.2, 0.2, 0.02, low);
    const TriangleMesh top = sheet(0.16, 0.16, 0.02, high);
    const int offset = static_cast<int>(m.vertices.size());
    for (const auto& v : top.vertices) m.vertices.push_back(v);
    for (const auto& t : top.triangles)
      m.triangles.push_back(t + Eigen::Vector3i::Constant(offset));
    ClothOptions o;
    o.self_collision_distance = on ? d : 0;
    Cloth c(m, knit_material(), o);
    c.add_collider(PlaneShape{Vec3::UnitZ(), 0});
    for (int s = 0; s < 240; ++s) c.step(1.0 / 240);
    // Every top particle over the bottom sheet stays above the bottom layer there (it may nestle
    // into a triangle of it, so the vertical gap can be below d).
    double lowest_gap = 1e9;
    for (int i = offset; i < static_cast<int>(m.vertices.size()); ++i) {
      const Vec3& p = c.positions()[i];
      if (std::abs(p.x()) > 0.09 || std::abs(p.y()) > 0.09) continue;
      double below = -1e9;
      for (int j = 0; j < offset; ++j) {
        const Vec3& q = c.positions()[j];
        if (std::hypot(q.x() - p.x(), q.y() - p.y()) < 0.015) below = std::max(below, q.z());
      }
      lowest_gap = std::min(lowest_gap, p.z() - below);
    }
    if (on) {
      EXPECT_GT(lowest_gap, 0.25 * d);
    } else {
      EXPECT_LT(lowest_gap, 0.1 * d);  // without it the top sheet falls through to the table
    }
  }
}

TEST(Cloth, TouchedLayerGraspTakesTheTopSheetOnly) {
  // Two flat sheets 1 cm apart (a garment lying flat): a 3 cm pinch on the top one takes both
  // with grasp(), only the top one with grasp_touched_layer().
  Eigen::Isometry3d low = Eigen::Isometry3d::Identity(), high = low;
  low.translation() = Vec3(0, 0, 0.10);
  high.translation() = Vec3(0, 0, 0.11);
  TriangleMesh m = sheet(0.2, 0.2, 0.02, low);
  const int offset = static_cast<int>(m.vertices.size());
  const TriangleMesh top = sheet(0.2, 0.2, 0.02, high);
  for (const auto& v : top.vertices) m.vertices.push_back(v);
  for (const auto& t : top.triangles) m.triangles.push_back(t + Eigen::Vector3i::Constant(offset));
  const Eigen::Isometry3d pinch(Eigen::Translation3d(0.0, 0.0, 0.112));
  auto layers = [&](bool touched) {
    Cloth c(m, knit_material());
    const int id = touched ? c.grasp_touched_layer(pinch, 0.03, 10) : c.grasp(pinch, 0.03, 10);
    EXPECT_GE(id, 0);
    // Held particles stay where the pinch holds them; the free ones fall.
    const std::vector<Vec3> before = c.positions();
    for (int k = 0; k < 12; ++k) c.step(1.0 / 240);
    int bottom = 0, upper = 0;
    for (int i = 0; i < static_cast<int>(m.vertices.size()); ++i)
      if ((c.positions()[i] - before[i]).norm() < 1e-9) (i < offset ? bottom : upper) += 1;
    EXPECT_EQ(bottom + upper, c.grasp_status(id).particles);
    return std::pair{bottom, upper};
  };
  const auto [b_all, t_all] = layers(false);
  const auto [b_top, t_top] = layers(true);
  EXPECT_GT(b_all, 0);
  EXPECT_EQ(t_all, t_top);
  EXPECT_GT(t_top, 4);
  EXPECT_EQ(b_top, 0);
  // Nothing in reach: −1, as grasp().
  Cloth c(m, knit_material());
  EXPECT_EQ(c.grasp_touched_layer(Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.5)), 0.03, 10),
            -1);
  EXPECT_INVALID(c.grasp_touched_layer(pinch, 0.0, 10), "reach");
}

TEST(Cloth, PinchDistanceIsTheDistanceToTheFingersSpan) {
  // Fingertips at (0, 0, 0.1) approaching straight down (frame z = −world z): the span runs up
  // to the palm end (0, 0, 0.1 + span).
  Eigen::Isometry3d pinch(Eigen::Translation3d(0, 0, 0.1));
  pinch.linear() = Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitX()).toRotationMatrix();
  EXPECT_NEAR(pinch_distance(pinch, 0.07, Vec3(0, 0, 0.1)), 0, 1e-15);
  EXPECT_NEAR(pinch_distance(pinch, 0.07, Vec3(0.02, 0, 0.15)), 0.02, 1e-15);  // beside
  EXPECT_NEAR(pinch_distance(pinch, 0.07, Vec3(0, 0.03, 0.06)), 0.05, 1e-15);  // past the tips
  EXPECT_NEAR(pinch_distance(pinch, 0.07, Vec3(0, 0, 0.2)), 0.03, 1e-15);      // past the palm
  EXPECT_NEAR(pinch_distance(pinch, 0.0, Vec3(0.03, 0, 0.14)), 0.05, 1e-15);   // span 0: a ball
}

TEST(Cloth, FingerSpanCatchesAWallThatCurvesAwayFromTheTips) {
  // A wall hanging from a rim along y at z = 0.2, sloping away (5 cm out per 7 cm down): the
  // boundary grasp puts the fingertips 7 cm below the rim on the approach line, 4.1 cm from the
  // wall — a 3 cm pinch at the tips misses it; fingers 7 cm long straddle it at the rim.
  const Vec3 d = Vec3(0.05, 0, -0.07).normalized();
  Eigen::Isometry3d wall = Eigen::Isometry3d::Identity();
  wall.linear().col(0) = Vec3::UnitY();
  wall.linear().col(1) = d;
  wall.linear().col(2) = Vec3::UnitY().cross(d);
  wall.translation() = Vec3(0, 0, 0.2) + 0.1 * d;
  const TriangleMesh m = sheet(0.2, 0.2, 0.02, wall);
  Eigen::Isometry3d tips(Eigen::Translation3d(0, 0, 0.13));
  tips.linear() = Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitX()).toRotationMatrix();
  for (bool touched : {false, true}) {
    Cloth c(m, knit_material());
    auto grasp = [&](double span) {
      return touched ? c.grasp_touched_layer(tips, 0.03, 10, span) : c.grasp(tips, 0.03, 10, span);
    };
    EXPECT_EQ(grasp(0.0), -1) << "touched " << touched;
    const int id = grasp(0.07);
    ASSERT_GE(id, 0) << "touched " << touched;
    int rim = 0;
    for (int i : c.grasp_particles(id)) {
      EXPECT_LE(pinch_distance(tips, 0.07, c.positions()[i]), 0.03 + 1e-12);
      rim += std::abs(m.vertices[i].z() - 0.2) < 1e-9;
    }
    EXPECT_GE(rim, 3);  // the rim particles at y = 0, ±0.02 at least
    EXPECT_EQ(static_cast<int>(c.grasp_particles(id).size()), c.grasp_status(id).particles);
    EXPECT_INVALID(grasp(-0.01), "span");
    EXPECT_INVALID(grasp(std::nan("")), "span");
  }
}

TEST(Cloth, GraspHoldsBelowItsMaximumForceAndSlipsAbove) {
  Eigen::Isometry3d upright = Eigen::Isometry3d::Identity();
  upright.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitX()).toRotationMatrix();
  upright.translation() = Vec3(0, 0, 0.5);
  const TriangleMesh m = sheet(0.2, 0.2, 0.02, upright);
  const double weight = [&] {
    Cloth c(m, knit_material());
    return c.total_mass() * 9.81;
  }();
  for (const double factor : {3.0, 0.5}) {
    Cloth c(m, knit_material());
    Eigen::Isometry3d pinch = Eigen::Isometry3d::Identity();
    pinch.translation() = Vec3(0, 0, 0.6);  // top edge centre
    const int id = c.grasp(pinch, 0.045, factor * weight);
    ASSERT_GE(id, 0);
    EXPECT_GT(c.grasp_status(id).particles, 3);
    for (int s = 0; s < 240; ++s) {
      pinch.translation().x() = 0.1 * s / 240.0;  // carried sideways by 10 cm
      c.move_grasp(id, pinch);
      c.step(1.0 / 240);
    }
    const GraspStatus st = c.grasp_status(id);
    Vec3 centre = Vec3::Zero();
    for (const auto& p : c.positions()) centre += p;
    centre /= static_cast<double>(c.positions().size());
    if (factor > 1) {
      EXPECT_TRUE(st.active);
      EXPECT_FALSE(st.slipped);
      EXPECT_NEAR(st.force, weight, 0.25 * weight);  // at rest it holds the weight
      EXPECT_GT(centre.z(), 0.4);
    } else {
      EXPECT_FALSE(st.active);
      EXPECT_TRUE(st.slipped);
      EXPECT_LT(centre.z(), 0.0);  // it fell
    }
  }
  Cloth c(m, knit_material());
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Vec3(1, 1, 1);
  EXPECT_EQ(c.grasp(far, 0.02, 1.0), -1);  // nothing in reach: a result, not an error
  EXPECT_INVALID(c.grasp(far, 0, 1.0), "reach");
  EXPECT_INVALID(c.grasp_status(7), "grasp id 7");
}

// The finger pair: a hanging sheet's top edge between thumb and forefinger capsules is held when
// the fingers are closed and carried up; with the fingers open nothing is attached.
TEST(Cloth, FingerPairHoldsWhatIsBetweenThem) {
  Eigen::Isometry3d upright = Eigen::Isometry3d::Identity();
  upright.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitX()).toRotationMatrix();
  upright.translation() = Vec3(0, 0, 0.5);
  const TriangleMesh m = sheet(0.2, 0.2, 0.02, upright);  // top edge at z = 0.6, in the y = 0 plane
  auto fingers = [](double gap_y, double z) {
    // Thumb behind the sheet, forefinger in front, both along x over 4 cm of the top edge.
    const double r = 0.009, off = r + 0.5 * gap_y;
    return std::pair{CapsuleShape{{-0.02, -off, z}, {0.02, -off, z}, r},
                     CapsuleShape{{-0.02, off, z}, {0.02, off, z}, r}};
  };
  Eigen::Isometry3d pinch = Eigen::Isometry3d::Identity();
  pinch.translation() = Vec3(0, 0, 0.595);
  {
    Cloth c(m, knit_material());
    const auto [thumb, finger] = fingers(0.001, 0.595);  // closed: 1 mm between the surfaces
    const int id = c.grasp_between(thumb, finger, pinch, 0.004, 5.0);
    ASSERT_GE(id, 0);
    // Only the particles of the top row between the fingers (x in [−3, 3] cm).
    const GraspStatus st = c.grasp_status(id);
    EXPECT_GE(st.particles, 3);
    EXPECT_LE(st.particles, 5);
    for (int s = 0; s < 120; ++s) {
      pinch.translation().z() = 0.595 + 0.1 * s / 120.0;  // lifted by 10 cm
      c.move_grasp(id, pinch);
      c.step(1.0 / 240);
    }
    EXPECT_TRUE(c.grasp_status(id).active);
    double top = -1;
    for (const auto& p : c.positions()) top = std::max(top, p.z());
    EXPECT_NEAR(top, 0.695, 0.01);
  }
  {
    Cloth c(m, knit_material());
    const auto [thumb, finger] = fingers(0.03, 0.595);  // open hand: 3 cm apart
    EXPECT_EQ(c.grasp_between(thumb, finger, pinch, 0.004, 5.0), -1);
    const auto [t2, f2] = fingers(0.001, 0.3);  // closed, but nothing between them
    EXPECT_EQ(c.grasp_between(t2, f2, pinch, 0.004, 5.0), -1);
    EXPECT_INVALID(c.grasp_between(t2, f2, pinch, -1, 5.0), "max_gap");
    EXPECT_INVALID(c.grasp_between(CapsuleShape{{0, 0, 0}, {0, 0, 0.1}, -1}, f2, pinch, 0.004, 5.0),
                   "");
  }
}

// A moving support carries the cloth by friction (move_collider); a support that is only
// teleported (set_collider) slides away under it.
TEST(Cloth, MovingColliderCarriesTheClothByFriction) {
  const TriangleMesh m =
      sheet(0.1, 0.1, 0.02, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.005)));
  const BoxShape support{Eigen::Isometry3d(Eigen::Translation3d(0, 0, -0.05)), {0.3, 0.3, 0.05}};
  auto centroid = [](const Cloth& c) {
    Vec3 s = Vec3::Zero();
    for (const auto& p : c.positions()) s += p;
    return Vec3(s / static_cast<double>(c.positions().size()));
  };
  for (const bool carried : {true, false}) {
    Cloth c(m, knit_material());
    const int id = c.add_collider(support);
    for (int s = 0; s < 60; ++s) c.step(1.0 / 240);  // settle
    const double x0 = centroid(c).x();
    BoxShape moved = support;
    for (int s = 0; s < 240; ++s) {  // 1 s at 0.1 m/s along +x
      const Eigen::Isometry3d T(Eigen::Translation3d(0.1 / 240, 0, 0));
      if (carried) {
        c.move_collider(id, T);
      } else {
        moved.pose = T * moved.pose;
        c.set_collider(id, moved);
      }
      c.step(1.0 / 240);
    }
    const double dx = centroid(c).x() - x0;
    if (carried) {
      EXPECT_NEAR(dx, 0.1, 0.01);
    } else {
      EXPECT_LT(std::abs(dx), 0.01);
    }
    EXPECT_GT(centroid(c).z(), 0.0);  // still on top
  }
  Cloth c(m, knit_material());
  EXPECT_INVALID(c.move_collider(3, Eigen::Isometry3d::Identity()), "index 3");
  const int id = c.add_collider(SphereShape{});
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.linear() *= 2;
  EXPECT_INVALID(c.move_collider(id, bad), "rigid");
}

TEST(Cloth, DrapesOverTheScannedHeadWithoutEnteringIt) {
  HEMLINE_REQUIRE_SHARED_DATA(data);
  TriangleMesh head = io::read_obj(data / "head-scan-leeperrysmith/LeePerrySmith.obj");
  for (auto& v : head.vertices) v = 0.0495 * Vec3(v.x(), -v.z(), v.y());  // metres, z up
  const auto collider = std::make_shared<const MeshCollider>(head, 0.01);
  Vec3 crown = head.vertices.front();
  for (const auto& v : head.vertices)
    if (v.z() > crown.z()) crown = v;
  const double top = crown.z();
  Eigen::Isometry3d above = Eigen::Isometry3d::Identity();
  above.translation() = crown + Vec3(0, 0, 0.03);
  Cloth c(sheet(0.24, 0.24, 0.02, above), knit_material());
  c.add_collider(MeshShape{collider});
  int contacts = 0;
  int inside = 0;
  for (int s = 0; s < 240; ++s) {
    contacts += c.step(1.0 / 240).contacts;
    // It lands on the crown (later it slides off the bald scan).
    if (s == 60) {
      EXPECT_GT(c.positions()[c.positions().size() / 2].z(), top - 0.005);
    }
    for (const auto& p : c.positions()) inside += collider->closest(p).distance < 0;
  }
  EXPECT_GT(contacts, 100);
  EXPECT_EQ(inside, 0);  // no particle ever inside the head
}

TEST(Cloth, BadInputIsNamed) {
  const TriangleMesh m = sheet(0.1, 0.1, 0.05);
  ClothMaterial mat;
  mat.stretch_stiffness = -1;
  EXPECT_INVALID(Cloth(m, mat), "compliance");
  mat = {};
  mat.density = std::nan("");
  EXPECT_INVALID(Cloth(m, mat), "density");
  mat = {};
  mat.friction_kinetic = 0.9;
  EXPECT_INVALID(Cloth(m, mat), "mu_k <= mu_s");
  ClothOptions o;
  o.substeps = 0;
  EXPECT_INVALID(Cloth(m, {}, o), "substeps");
  TriangleMesh bad = m;
  bad.triangles.push_back(bad.triangles.front());
  bad.triangles.push_back(bad.triangles.front());
  EXPECT_INVALID(Cloth(bad, {}), "non-manifold");
  Cloth c(m, {});
  EXPECT_INVALID(c.step(0), "dt");
  EXPECT_INVALID(c.set_position(0, Vec3::Zero()), "not pinned");
}

}  // namespace
}  // namespace hemline::sim
