#include "hemline/model/abcm.hpp"

#include <gtest/gtest.h>

#include "hemline/model/experiments.hpp"
#include "hemline/topology/curves.hpp"
#include "test_util.hpp"

namespace hemline::model {

TEST(Abcm, Figure52RectangleBecomesSmooth) {
  const ExperimentResult r = smoothness_experiment();
  EXPECT_NEAR(r.min_angle_before, M_PI / 2, 1e-9);
  EXPECT_GE(r.min_angle_after,
            r.target_angle - 1e-3);  // every angle reached φ = (N−2)/N π k_smooth
  EXPECT_NEAR(r.target_angle, 58.0 / 60.0 * M_PI * 0.8, 1e-12);
  EXPECT_NEAR(r.length_after, r.length_before, 1e-3 * r.length_before);  // arc length kept
}

TEST(Abcm, Figure53WritheAndPlanarity) {
  const auto coil = coiled_loop(0.74);
  EXPECT_NEAR(topology::writhe(coil), 0.74, 1e-6);
  EXPECT_NEAR(topology::arc_length(coil), 0.82, 0.01);  // 50 points
  // The thesis's reading: (c)'s planarity stiffer (c_s = 1) than (d)'s (0.05); 0.74 → 0.98 there.
  EXPECT_DOUBLE_EQ(EntanglementOptions{}.c_plan_c, 1.0);
  const auto r = entanglement_experiments();
  ASSERT_EQ(r.size(), 3u);
  EXPECT_NEAR(r[0].writhe_after, 0.5, 0.01);         // (b): writhe constraint d = 0.5
  EXPECT_GT(r[1].writhe_after, r[1].writhe_before);  // (c): planarity alone increases writhe
  EXPECT_LT(r[1].planarity_rms_after, 0.5 * r[1].planarity_rms_before);
  EXPECT_LT(std::abs(r[2].writhe_after), 0.05);  // (d): flattened and disentangled
  EXPECT_LT(r[2].planarity_rms_after, 0.5 * r[2].planarity_rms_before);
  for (const auto& e : r)
    EXPECT_NEAR(e.length_after, e.length_before, 1e-3 * e.length_before) << e.name;
  // (c) with (d)'s soft planarity, hemline's earlier choice: the writhe rises far more.
  EntanglementOptions soft;
  soft.c_plan_c = 0.05;
  const auto s = entanglement_experiments(200, soft);
  EXPECT_GT(s[1].writhe_after, r[1].writhe_after + 0.2);
  EXPECT_DOUBLE_EQ(s[0].writhe_after, r[0].writhe_after);  // (b) and (d) untouched
  EXPECT_DOUBLE_EQ(s[2].writhe_after, r[2].writhe_after);
  soft.c_plan_c = 0;
  EXPECT_INVALID(entanglement_experiments(200, soft), "c_plan_c = 0");
}

TEST(Abcm, ResampleAndStretchTolerance) {
  std::vector<Vec3> circle;
  for (int i = 0; i < 100; ++i)
    circle.emplace_back(0.08 * std::cos(2 * M_PI * i / 100), 0.08 * std::sin(2 * M_PI * i / 100),
                        0);
  const auto pts = resample_closed(circle, 0.01);
  EXPECT_EQ(pts.size(), 50u);  // 2π·0.08 m / 1 cm
  ConstraintSystem s;
  AbcmParams p;
  p.stretch_hi = 0.5;
  p.smoothness = p.planarity = p.writhe = p.self_avoid = false;
  const Abcm a = add_abcm(s, pts, p);
  // Pull one point outwards by 2 cm: within 50 % stretch the loop relaxes but keeps some stretch.
  s.points()[static_cast<std::size_t>(a.first)] += Vec3(0.02, 0, 0);
  s.pin(a.first);
  s.project(50);
  const double L = topology::arc_length(a.points(s));
  EXPECT_GT(L, topology::arc_length(pts));
  EXPECT_LT(s.max_violation(), 1e-9);
}

TEST(Abcm, SkeletonConnectsAndAlignsToItsOpenings) {
  // A "pair of pants": waist and two legs as circles, a star skeleton from the centre to each.
  ConstraintSystem s;
  auto ring = [](const Vec3& c, const Vec3& normal, double r) {
    const Vec3 u = normal.unitOrthogonal(), v = normal.cross(u);
    std::vector<Vec3> l;
    for (int i = 0; i < 30; ++i) {
      const double t = 2 * M_PI * i / 30;
      l.push_back(c + r * (std::cos(t) * u + std::sin(t) * v));
    }
    return l;
  };
  AbcmParams ap;
  std::vector<Abcm> abcms;
  const Vec3 ends[3] = {{0, 0, 0.3}, {-0.1, 0, -0.5}, {0.1, 0, -0.5}};
  for (const auto& e : ends)
    abcms.push_back(add_abcm(s, ring(e, -e.normalized(), 0.08), ap));  // normals point inwards
  std::vector<std::vector<Vec3>> branches;
  for (const auto& e : ends)
    branches.push_back({0.5 * e + Vec3(0.03, 0, 0), e + Vec3(0.05, 0.02, 0)});
  const Skeleton sk = add_skeleton(s, {0, 0, 0}, branches, abcms);
  EXPECT_EQ(sk.branches.size(), 3u);
  s.project(100);
  for (std::size_t b = 0; b < 3; ++b) {
    Vec3 m = Vec3::Zero();
    for (const auto& p : abcms[b].points(s)) m += p;
    m /= abcms[b].count;
    EXPECT_LT((s.points()[static_cast<std::size_t>(sk.branches[b].back())] - m).norm(), 2e-3)
        << "branch " << b;
  }
  EXPECT_LT(s.max_violation(), 0.01);
}

TEST(Abcm, BadInputIsRejected) {
  ConstraintSystem s;
  AbcmParams p;
  p.k_smooth = 1.5;
  const std::vector<Vec3> sq = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  EXPECT_INVALID(add_abcm(s, sq, p), "k_smooth = 1.5 must lie in [0, 1]");
  EXPECT_INVALID(add_abcm(s, std::vector<Vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}),
                 "at least 4 points");
  EXPECT_INVALID(add_abcm(s, std::vector<Vec3>{{0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}}),
                 "coincide");
  EXPECT_INVALID(
      add_abcm(s, std::vector<Vec3>{{0, 0, 0}, {std::nan(""), 0, 0}, {1, 0, 0}, {0, 1, 0}}),
      "not finite");
  EXPECT_INVALID(resample_closed(sq, 0.0), "spacing");
  EXPECT_INVALID(s.project(-1), "iterations");
  EXPECT_INVALID(s.add(Constraint{"x", ConstraintKind::kEquality, 2.0, {0}, nullptr}),
                 "stiffness = 2 must lie in [0, 1]");
}

}  // namespace hemline::model
