// The initial grasp (eq. 4.15) on generated garment-like point sets with known answers, and the
// boundary grasp (eqs. 4.16–4.19) on circles and stadium loops in known planes.
#include "hemline/detect/grasp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hemline/core/error.hpp"
#include "test_util.hpp"

using namespace hemline;
using namespace hemline::detect;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A flat cap-like shape on the table: along the in-plane axis `dir` from s = −0.11 (closed,
// narrow crown: half width 0.04) to s = +0.11 (open rim: half width 0.125), 1 cm high with a
// 2 cm bump at `bump_s` (the highest point), sampled every 5 mm.
std::vector<Eigen::Vector3d> tapered(const Eigen::Vector2d& dir, const Eigen::Vector2d& c,
                                     double bump_s = 0.0) {
  const Eigen::Vector2d d = dir.normalized(), n(-d.y(), d.x());
  std::vector<Eigen::Vector3d> pts;
  for (double s = -0.11; s <= 0.11 + 1e-9; s += 0.005) {
    const double hw = 0.04 + (s + 0.11) / 0.22 * 0.085;
    for (double t = -hw; t <= hw + 1e-9; t += 0.005) {
      const Eigen::Vector2d p = c + s * d + t * n;
      const double z = 0.01 + 0.02 * std::exp(-(std::pow(s - bump_s, 2) + t * t) / 1e-4);
      pts.emplace_back(p.x(), p.y(), z);
    }
  }
  return pts;
}

// A circle of radius r in the plane through c with normal nrm, N points.
std::vector<Eigen::Vector3d> circle(const Eigen::Vector3d& c, const Eigen::Vector3d& nrm, double r,
                                    int N) {
  const Eigen::Vector3d n = nrm.normalized();
  Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < N; ++i) {
    const double t = 2 * kPi * i / N;
    p.push_back(c + r * (std::cos(t) * e1 + std::sin(t) * e2));
  }
  return p;
}

}  // namespace

TEST(InitialGrasp, Eq415LinePointAndFrame) {
  // Opening towards +x: v₁ = +x after the width rule, the line at ½√λ₁; the bump sits there.
  const auto probe = tapered({1, 0}, {0.1, 0.05});
  const InitialGrasp g0 = initial_grasp(probe);
  ASSERT_TRUE(g0.found) << g0.message;
  EXPECT_NEAR(g0.v1.x(), 1.0, 1e-4);
  const double s_line = 0.5 * std::sqrt(g0.lambda1);
  // Mean of a tapered shape lies towards the wide end.
  EXPECT_GT(g0.mean.x(), 0.1);
  const double bump = g0.mean.x() - 0.1 + s_line;
  const InitialGrasp g = initial_grasp(tapered({1, 0}, {0.1, 0.05}, bump));
  ASSERT_TRUE(g.found);
  EXPECT_NEAR((g.position - g.mean).dot(g.v1), s_line, 0.0101);
  EXPECT_NEAR(g.position.y(), 0.05, 0.006);  // the bump's top, not just any line point
  EXPECT_GT(g.position.z(), 0.026);
  EXPECT_GT(g.width_v1_end, 1.8 * g.width_other_end);
  EXPECT_TRUE(g.approach.isApprox(Eigen::Vector3d(0, 0, -1)));
  EXPECT_TRUE(g.orientation.isApprox(-g.v1));
  EXPECT_GT(g.line_points, 30);
  // The hand frame: z = approach, x = orientation; pre-grasp 5 cm above.
  EXPECT_TRUE(g.grasp.linear().col(2).isApprox(g.approach));
  EXPECT_TRUE(g.grasp.linear().col(0).isApprox(g.orientation));
  EXPECT_TRUE(g.pre_grasp.translation().isApprox(g.position + Eigen::Vector3d(0, 0, 0.05)));
  EXPECT_TRUE(g.grasp.linear().isApprox(g.pre_grasp.linear()));
}

TEST(InitialGrasp, LineOffsetMovesTheGraspTowardsTheOpening) {
  const auto pts = tapered({1, 0}, {0, 0});
  InitialGraspOptions o;
  o.line_offset = 1.4;
  const InitialGrasp a = initial_grasp(pts), b = initial_grasp(pts, o);
  ASSERT_TRUE(a.found && b.found);
  EXPECT_NEAR((b.position - b.mean).dot(b.v1), 1.4 * std::sqrt(b.lambda1), 0.0101);
  EXPECT_GT(b.position.x(), a.position.x() + 0.05);
  o.line_offset = -1;
  EXPECT_INVALID(initial_grasp(pts, o), "line offset");
}

TEST(InitialGrasp, WidthRuleResolvesTheSignAndPicksTheHand) {
  for (double deg = 0; deg < 360; deg += 30) {
    const double a = deg * kPi / 180;
    const Eigen::Vector2d dir(std::cos(a), std::sin(a));
    const InitialGrasp g = initial_grasp(tapered(dir, {0, 0}));
    ASSERT_TRUE(g.found);
    EXPECT_GT(g.v1.head<2>().dot(dir), 0.999) << deg;
    // o = −v₁: the left hand when o points to the robot's left (+y).
    if (std::abs(dir.y()) > 0.1) {
      EXPECT_EQ(g.hand, dir.y() < 0 ? robot::Hand::Left : robot::Hand::Right) << deg;
    }
    InitialGraspOptions nar;
    nar.opening_end = OpeningEnd::Narrower;
    EXPECT_LT(initial_grasp(tapered(dir, {0, 0}), nar).v1.head<2>().dot(dir), -0.999) << deg;
  }
}

TEST(InitialGrasp, PostGraspTurnsTheOpeningToTheFace) {
  const InitialGrasp g = initial_grasp(tapered({0.3, 1}, {0, 0}));
  const Eigen::Vector3d face(1, -1, 0.7);
  const Eigen::Isometry3d X = post_grasp_pose(g, {0, 0.1, 0.4}, face);
  // v₁ is carried with the hand: in the hand frame it is −x, so −X.x must face `face`.
  const Eigen::Vector3d shown = -X.linear().col(0);
  EXPECT_NEAR(shown.dot(Eigen::Vector3d(1, -1, 0).normalized()), 1.0, 1e-9);
  EXPECT_TRUE(X.linear().col(2).isApprox(Eigen::Vector3d(0, 0, -1)));
  EXPECT_TRUE(X.translation().isApprox(Eigen::Vector3d(0, 0.1, 0.4)));
  EXPECT_INVALID(post_grasp_pose(g, {0, 0, 0}, {0, 0, 1}), "face");
}

TEST(InitialGrasp, BadInput) {
  std::vector<Eigen::Vector3d> few(5, Eigen::Vector3d::Zero());
  EXPECT_INVALID(initial_grasp(few), "at least 10");
  auto pts = tapered({1, 0}, {0, 0});
  pts[7].y() = std::nan("");
  EXPECT_INVALID(initial_grasp(pts), "point 7");
  InitialGraspOptions o;
  o.line_distance_m = 0;
  EXPECT_INVALID(initial_grasp(tapered({1, 0}, {0, 0}), o), "line distance");
  o = {};
  o.left = {0, 0, 2};
  EXPECT_INVALID(initial_grasp(tapered({1, 0}, {0, 0}), o), "parallel");
  EXPECT_EQ(parse_opening_end("wider"), OpeningEnd::Wider);
  EXPECT_INVALID(parse_opening_end("open"), "as_computed");
}

TEST(InitialGrasp, NoPointNearTheLineIsAResult) {
  // Two blobs far apart: the line at ½√λ₁ passes through the empty middle part.
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 50; ++i) {
    pts.emplace_back(-0.3 + 0.001 * (i % 5), 0.001 * (i / 5), 0.01);
    pts.emplace_back(0.3 + 0.001 * (i % 5), 0.001 * (i / 5), 0.01);
  }
  InitialGraspOptions o;
  o.opening_end = OpeningEnd::AsComputed;
  const InitialGrasp g = initial_grasp(pts, o);
  EXPECT_FALSE(g.found);
  EXPECT_NE(g.message.find("grasp line"), std::string::npos);
}

TEST(BoundaryGrasp, CircleFacingTheCameraLeftAndRight) {
  // A rim of circumference 0.5 m facing the camera at +x; held in front of the robot.
  // The robot looks from −x (its left is +y).
  const Eigen::Vector3d c(0, 0, 0.4), view(1.0, 0, 1.0), robot(-0.6, 0, 0.5);
  const auto rim = circle(c, view - c, 0.5 / (2 * kPi), 100);
  for (robot::Hand hand : {robot::Hand::Left, robot::Hand::Right}) {
    BoundaryGraspPlanner planner(hand, robot, view);
    const BoundaryGrasp g = planner.update(rim);
    ASSERT_TRUE(g.found) << g.message;
    EXPECT_NEAR(g.segment.length_m, 0.05, 0.0026);
    EXPECT_NEAR(g.segment.E_curv,
                (0.05 / (2 * 0.5 / (2 * kPi) * std::sin(0.05 / 2 / (0.5 / (2 * kPi))))), 0.01);
    // The minimum of E_orient: clockwise seen from the robot, the segment runs up (left hand) /
    // down (right hand), i.e. on the robot's left (+y) for the left hand.
    const Eigen::Vector3d mid = g.pre_grasp_position;
    if (hand == robot::Hand::Left) {
      EXPECT_GT(mid.y(), 0.07);
    } else {
      EXPECT_LT(mid.y(), -0.07);
    }
    // In a plane whose normal is 31° above the horizontal, straight down in the plane has
    // z = −cos 31° = −0.857.
    EXPECT_LT(g.segment.E_orient, -0.85);
    // The circle's plane is tilted 45° out of the table plane: the approach is limited to 20°.
    EXPECT_TRUE(g.approach_limited);
    EXPECT_NEAR(std::asin(std::abs(g.approach.z())) * 180 / kPi, 20.0, 1e-6);
    EXPECT_LT(g.approach.x(), 0);  // away from the camera, into the garment
    EXPECT_TRUE(g.position.isApprox(g.pre_grasp_position + 0.07 * g.approach));
    // o from p_n to … : p_n − p_{n+l} (left) and p_{n+l} − p_n (right) both point down.
    EXPECT_LT(g.orientation.z(), -0.9);
    EXPECT_TRUE(g.grasp.linear().col(2).isApprox(g.approach));
  }
}

TEST(BoundaryGrasp, EitherOrderGivesTheSameSegmentAndAVerticalPlaneIsNotLimited) {
  const Eigen::Vector3d c(0, 0, 0.4), view(1.0, 0, 0.4), robot(-0.6, 0, 0.4);
  auto rim = circle(c, {1, 0, 0}, 0.08, 64);
  BoundaryGraspPlanner p1(robot::Hand::Left, robot, view), p2(robot::Hand::Left, robot, view);
  const BoundaryGrasp a = p1.update(rim);
  std::reverse(rim.begin(), rim.end());
  const BoundaryGrasp b = p2.update(rim);
  ASSERT_TRUE(a.found && b.found);
  EXPECT_FALSE(a.approach_limited);
  EXPECT_TRUE(a.approach.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-6));
  EXPECT_TRUE(a.pre_grasp_position.isApprox(b.pre_grasp_position, 1e-9));
}

TEST(BoundaryGrasp, StabilityTermPrefersThePreviousSegment) {
  // A stadium (two straight 12 cm sides) viewed from +x: both straight sides have E_curv = 1;
  // with α₃ = 0 the first frame picks one; a second frame moved 1 cm keeps that side.
  std::vector<Eigen::Vector3d> loop;
  const double r = 0.03;
  for (int i = 0; i <= 24; ++i) loop.emplace_back(0, -0.06 + 0.005 * i, 0.4 + r);
  for (int i = 1; i < 12; ++i) {
    const double t = kPi / 2 - kPi * i / 12;
    loop.emplace_back(0, 0.06 + r * std::cos(t), 0.4 + r * std::sin(t));
  }
  for (int i = 0; i <= 24; ++i) loop.emplace_back(0, 0.06 - 0.005 * i, 0.4 - r);
  for (int i = 1; i < 12; ++i) {
    const double t = -kPi / 2 - kPi * i / 12;
    loop.emplace_back(0, -0.06 + r * std::cos(t), 0.4 + r * std::sin(t));
  }
  BoundaryGraspOptions o;
  o.alpha_orient = 0;
  BoundaryGraspPlanner planner(robot::Hand::Left, {-1, 0, 0.4}, {1, 0, 0.4}, o);
  const BoundaryGrasp f1 = planner.update(loop);
  ASSERT_TRUE(f1.found);
  EXPECT_NEAR(f1.segment.E_curv, 1.0, 1e-9);
  EXPECT_EQ(f1.segment.E_dist, 0.0);
  auto moved = loop;
  for (auto& p : moved) p.z() += 0.01;
  const BoundaryGrasp f2 = planner.update(moved);
  ASSERT_TRUE(f2.found);
  EXPECT_EQ(f2.frames, 2);
  EXPECT_NEAR(f2.pre_grasp_position.z() - f1.pre_grasp_position.z(), 0.01, 1e-9);
  EXPECT_NEAR(std::abs(f2.pre_grasp_position.y() - f1.pre_grasp_position.y()), 0.0, 0.0051);
  EXPECT_NEAR(f2.segment.E_dist, 0.01 / 0.05, 1e-6);
}

TEST(BoundaryGrasp, FeasibilityPassesOverSegmentsInOrderOfE) {
  // The left hand's best segment lies at y > 0 (previous test); a feasibility test that accepts
  // only y < 0 (say, what the arm reaches) gets the lowest-E segment there. Oracle: every
  // segment's E and y, recorded by a test that accepts none.
  const Eigen::Vector3d c(0, 0, 0.4), view(1.0, 0, 1.0), robot(-0.6, 0, 0.5);
  const auto rim = circle(c, view - c, 0.5 / (2 * kPi), 100);
  std::vector<std::pair<double, double>> all;  // (E, y)
  BoundaryGraspPlanner none(robot::Hand::Left, robot, view);
  const BoundaryGrasp g0 = none.update(rim, [&](const BoundaryGrasp& g) {
    all.emplace_back(g.segment.E, g.pre_grasp_position.y());
    return false;
  });
  EXPECT_FALSE(g0.found);
  EXPECT_NE(g0.message.find("no feasible segment (100 rejected)"), std::string::npos) << g0.message;
  ASSERT_EQ(all.size(), 100U);
  EXPECT_TRUE(std::is_sorted(all.begin(), all.end(),
                             [](const auto& a, const auto& b) { return a.first < b.first; }));
  // The first accepted one in that order (ties keep the boundary's order).
  const auto first =
      std::find_if(all.begin(), all.end(), [](const auto& e) { return e.second < 0; });
  ASSERT_NE(first, all.end());
  const double best_right = first->first;
  const int before = static_cast<int>(first - all.begin());
  BoundaryGraspPlanner planner(robot::Hand::Left, robot, view);
  const BoundaryGrasp g =
      planner.update(rim, [](const BoundaryGrasp& s) { return s.pre_grasp_position.y() < 0; });
  ASSERT_TRUE(g.found) << g.message;
  EXPECT_LT(g.pre_grasp_position.y(), 0);
  EXPECT_DOUBLE_EQ(g.segment.E, best_right);
  EXPECT_EQ(g.rejected, before);
  EXPECT_GT(g.rejected, 10);
  // Without a test: the unconstrained best, nothing rejected.
  BoundaryGraspPlanner free(robot::Hand::Left, robot, view);
  const BoundaryGrasp f = free.update(rim);
  EXPECT_EQ(f.rejected, 0);
  EXPECT_DOUBLE_EQ(f.segment.E, all.front().first);
}

TEST(BoundaryGrasp, ShortBoundaryAndBadInput) {
  BoundaryGraspPlanner planner(robot::Hand::Right, {-1, 0, 0}, {1, 0, 0});
  const BoundaryGrasp g = planner.update(circle({0, 0, 0.3}, {1, 0, 0}, 0.005, 10));
  EXPECT_FALSE(g.found);
  EXPECT_NE(g.message.find("not longer"), std::string::npos);
  EXPECT_INVALID(planner.update({{0, 0, 0}, {1, 0, 0}}), "at least 3");
  EXPECT_INVALID(planner.update({{0, 0, 0}, {1, 0, 0}, {0, std::nan(""), 0}}), "point 2");
  BoundaryGraspOptions o;
  o.segment_length_m = -1;
  EXPECT_INVALID(BoundaryGraspPlanner(robot::Hand::Left, {-1, 0, 0}, {1, 0, 0}, o),
                 "segment length");
  o = {};
  o.max_approach_tilt_deg = 100;
  EXPECT_INVALID(BoundaryGraspPlanner(robot::Hand::Left, {-1, 0, 0}, {1, 0, 0}, o), "tilt");
}
