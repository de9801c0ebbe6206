#include "hemline/head/fit.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "test_util.hpp"

namespace hemline::head {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;

Mat3 upright(double yaw) {
  const Vec3 d(std::cos(yaw), std::sin(yaw), 0), z = Vec3::UnitZ();
  Mat3 R;
  R << d.cross(z), d, z;
  return R;
}

// Nearest positive ray parameter of o + t r on an ellipsoid (inf: none).
double hit(const Ellipsoid& e, const Vec3& o, const Vec3& r) {
  const Vec3 half(e.a, e.b, e.c);
  const Vec3 lo = to_local(e, o).cwiseQuotient(half),
             lr = (e.axes.transpose() * r).cwiseQuotient(half);
  const double A = lr.squaredNorm(), B = 2 * lo.dot(lr), C = lo.squaredNorm() - 1;
  const double disc = B * B - 4 * A * C;
  if (disc < 0) return std::numeric_limits<double>::infinity();
  const double t = (-B - std::sqrt(disc)) / (2 * A);
  return t > 0 ? t : std::numeric_limits<double>::infinity();
}

struct Synthetic {
  Ellipsoid head, nose;
  Vec3 tip, camera;
  std::vector<Vec3> points;
};

// A head ellipsoid (b = c) with a nose near where eq. 6.4 expects it (b in front of C, c/3 below),
// seen by a pinhole camera 0.9 m away from 45° above, 0.1° per pixel, depth noise σ.
Synthetic synthetic_head(double yaw, bool with_nose, double noise = 0.0, std::uint64_t seed = 1) {
  Synthetic s;
  s.head.center = Vec3(0.02, -0.01, 0.35);
  s.head.axes = upright(yaw);
  s.head.a = 0.075;
  s.head.b = s.head.c = 0.1;
  s.nose.axes = s.head.axes;
  s.nose.a = 0.011;
  s.nose.b = 0.02;
  s.nose.c = 0.03;  // the bridge runs up towards the forehead
  s.nose.center =
      s.head.center + (0.94 * s.head.b - 0.004) * s.head.v() - (s.head.c / 3 - 0.008) * s.head.w();
  s.tip = s.nose.center + s.nose.b * s.nose.v();
  s.camera = s.head.center + 0.9 * Vec3(std::cos(45 * kDeg), 0, std::sin(45 * kDeg));
  const Vec3 f = (s.head.center - s.camera).normalized();
  const Vec3 right = f.cross(Vec3::UnitZ()).normalized(), down = f.cross(right);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0, 1);
  for (int i = -100; i <= 100; ++i)
    for (int j = -100; j <= 100; ++j) {
      const Vec3 r = (f + std::tan(0.1 * kDeg) * (i * right + j * down)).normalized();
      double t = hit(s.head, s.camera, r);
      if (with_nose) t = std::min(t, hit(s.nose, s.camera, r));
      if (!std::isfinite(t)) continue;
      s.points.push_back(s.camera + (t + noise * N(rng)) * r);
    }
  return s;
}

TEST(SymmetryCandidates, FindTheMirrorPlaneOfAMirroredSet) {
  // A bumpy surface mirrored across the vertical plane through c0 facing d(γ).
  const double gamma = 12 * kDeg;
  const Vec3 c0(0.1, 0.05, 0.3);
  const Mat3 R = upright(gamma);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<Eigen::Vector3d> bumps;  // (|s|, t, height)
  for (int k = 0; k < 12; ++k)
    bumps.emplace_back(0.06 * std::abs(U(rng)), 0.08 * U(rng), 0.02 * U(rng));
  std::vector<Vec3> pts;
  for (double s = -0.08; s <= 0.08; s += 0.002)
    for (double t = -0.1; t <= 0.1; t += 0.002) {
      double r = -8 * (s * s + 0.3 * t * t);
      for (const auto& b : bumps)
        r +=
            b.z() * std::exp(-(std::pow(std::abs(s) - b.x(), 2) + std::pow(t - b.y(), 2)) / 0.0004);
      pts.push_back(c0 + s * R.col(0) + r * R.col(1) + t * R.col(2));
    }
  const Vec3 camera = c0 + Vec3(0.7, 0.0, 0.7);
  const auto cands = symmetry_candidates(pts, camera);
  ASSERT_FALSE(cands.empty());
  EXPECT_NEAR(cands.front().yaw, gamma, 1.01 * kDeg);
  EXPECT_LE(std::abs(cands.front().offset_m), 0.004);
  EXPECT_LT(cands.front().measure_m, 0.001);
  // A wrong rotation is clearly less symmetric.
  HeadFitOptions o;
  o.yaw_range_deg = 0;  // only the camera's direction, 12° off
  const auto off = symmetry_candidates(pts, camera, o);
  ASSERT_FALSE(off.empty());
  EXPECT_GT(off.front().measure_m, 3 * cands.front().measure_m);
}

TEST(RefineThesis, RecoversAnEllipsoidFromExactUpperPoints) {
  Ellipsoid truth;
  truth.center = Vec3(0.1, 0.2, 0.4);
  truth.axes = upright(0.3);
  truth.a = 0.078;
  truth.b = truth.c = 0.098;
  std::vector<Vec3> pts;
  for (int i = 1; i < 40; ++i)
    for (int j = 0; j < 80; ++j) {
      const double t = 0.5 * kPi * i / 40, p = 2 * kPi * j / 80;  // upper half, w > 0
      pts.push_back(truth.center + truth.axes * Vec3(truth.a * std::sin(t) * std::cos(p),
                                                     truth.b * std::sin(t) * std::sin(p),
                                                     truth.c * std::cos(t)));
    }
  const Vec3 pivot = truth.center + truth.b * truth.v();
  // The initial ellipsoid: a 1 cm off, turned 4° about the pivot's vertical, moved 8 mm, 6 mm.
  Ellipsoid e0 = truth;
  e0.a = truth.a + 0.01;
  const Eigen::AngleAxisd turn(-4 * kDeg, truth.w());
  e0.axes = turn.toRotationMatrix() * truth.axes;
  e0.center = pivot + turn * (truth.center - pivot) + 0.008 * e0.v() - 0.006 * e0.w();
  HeadFitOptions o;
  o.generations = 150;
  o.max_points = 100000;  // every point
  const Refinement r = refine_thesis(pts, e0, pivot, o);
  EXPECT_NEAR(r.ellipsoid.a, truth.a, 2e-4);
  EXPECT_LT((r.ellipsoid.center - truth.center).norm(), 5e-4);
  EXPECT_LT(std::abs(r.ellipsoid.v().dot(truth.u())), 0.005);
  EXPECT_LT(rmsd(pts, r.ellipsoid), 2e-4);
  // The history starts at the initial ellipsoid and never rises.
  ASSERT_GE(r.rmsd_per_generation.size(), 2u);
  EXPECT_NEAR(r.rmsd_per_generation.front(), rmsd(pts, e0), 1e-12);
  for (std::size_t k = 1; k < r.rmsd_per_generation.size(); ++k)
    EXPECT_LE(r.rmsd_per_generation[k], r.rmsd_per_generation[k - 1]);
}

TEST(RefineFull, RecoversAllNineParametersFromTheWholeSurface) {
  Ellipsoid truth;
  truth.center = Vec3(-0.05, 0.1, 0.3);
  truth.axes = Eigen::AngleAxisd(0.2, Vec3(0.3, -0.4, 1).normalized()).toRotationMatrix();
  truth.a = 0.07;
  truth.b = 0.095;
  truth.c = 0.11;
  std::vector<Vec3> pts;
  for (int i = 1; i < 30; ++i)
    for (int j = 0; j < 60; ++j) {
      const double t = kPi * i / 30, p = 2 * kPi * j / 60;
      pts.push_back(truth.center + truth.axes * Vec3(truth.a * std::sin(t) * std::cos(p),
                                                     truth.b * std::sin(t) * std::sin(p),
                                                     truth.c * std::cos(t)));
    }
  Ellipsoid e0 = truth;
  e0.center += Vec3(0.006, -0.004, 0.005);
  e0.axes = Eigen::AngleAxisd(0.06, Vec3(1, 1, 0).normalized()).toRotationMatrix() * truth.axes;
  e0.a += 0.006;
  e0.b -= 0.005;
  e0.c += 0.004;
  HeadFitOptions o;
  o.full_generations = 400;
  const Refinement r = refine_full(pts, e0, o);
  EXPECT_LT((r.ellipsoid.center - truth.center).norm(), 5e-4);
  EXPECT_NEAR(r.ellipsoid.a, truth.a, 5e-4);
  EXPECT_NEAR(r.ellipsoid.b, truth.b, 5e-4);
  EXPECT_NEAR(r.ellipsoid.c, truth.c, 5e-4);
  EXPECT_LT(rmsd(pts, r.ellipsoid), 3e-4);
}

TEST(FitHead, RecoversASyntheticHeadSeenFrom45Degrees) {
  for (const double yaw : {0.0, 15 * kDeg, -18 * kDeg}) {
    const Synthetic s = synthetic_head(yaw, true, 0.0015);
    HeadFitOptions o;
    o.min_ncc = 0.4;  // the synthetic nose is an ellipsoid bump: it matches the template at 0.5
    const HeadFit f = fit_head(s.points, s.camera, o);
    ASSERT_TRUE(f.ok()) << to_string(f.status) << ": " << f.reason;
    EXPECT_NEAR(std::remainder(f.yaw - yaw, 2 * kPi), 0.0, 1 * kDeg) << yaw;
    EXPECT_NEAR(std::atan2(f.ellipsoid.v().y(), f.ellipsoid.v().x()), yaw, 1.5 * kDeg) << yaw;
    EXPECT_LT((f.nose - s.tip).norm(), 0.01) << yaw;
    EXPECT_GT(f.ncc, 0.4);
    EXPECT_LT(f.rmsd_m, 0.0025) << yaw;  // the noise is 1.5 mm
    EXPECT_NEAR(f.ellipsoid.a, s.head.a, 0.005) << yaw;
    EXPECT_NEAR(f.ellipsoid.b, s.head.b, 0.01) << yaw;
    EXPECT_LT((f.ellipsoid.center - s.head.center).norm(), 0.012) << yaw;
    EXPECT_GT(f.confidence, 0.35);
    EXPECT_EQ(f.rmsd_per_generation.size(), 31u);
  }
}

TEST(FitHead, SaysWhyItGivesNoEllipsoid) {
  const Synthetic s = synthetic_head(0.0, true);
  // Too few points.
  const std::vector<Vec3> few(s.points.begin(), s.points.begin() + 50);
  HeadFit f = fit_head(few, s.camera);
  EXPECT_EQ(f.status, HeadFitStatus::TooFewPoints);
  EXPECT_NE(f.reason.find("50 head points"), std::string::npos) << f.reason;
  // A view from below.
  f = fit_head(s.points, Vec3(1, 0, -0.5));
  EXPECT_EQ(f.status, HeadFitStatus::ViewFromBelow);
  // No nose: a bare ellipsoid (a ball, a bald back of the head).
  const Synthetic ball = synthetic_head(0.0, false);
  f = fit_head(ball.points, ball.camera);
  EXPECT_EQ(f.status, HeadFitStatus::NoFace) << f.reason;
  EXPECT_NE(f.reason.find("min_ncc"), std::string::npos) << f.reason;
  // Bad options and points are errors.
  HeadFitOptions o;
  o.pixel_m = 0;
  EXPECT_INVALID(fit_head(s.points, s.camera, o), "pixel_m");
  std::vector<Vec3> bad = s.points;
  bad[3].x() = std::nan("");
  EXPECT_INVALID(fit_head(bad, s.camera), "point 3");
}

TEST(HeadRegion, TakesTheLargestConnectedRegionInTheBox) {
  OrganizedCloud cloud(20, 10);
  for (auto& p : cloud.xyz()) p.setConstant(std::nanf(""));
  // Region A: 8 × 10 pixels, 5 mm apart; region B: 4 × 10, 1 m away; C outside the box.
  for (int v = 0; v < 10; ++v) {
    for (int u = 0; u < 8; ++u) cloud.xyz(u, v) = Eigen::Vector3f(0.005f * u, 0.005f * v, 0.2f);
    for (int u = 10; u < 14; ++u)
      cloud.xyz(u, v) = Eigen::Vector3f(1.0f + 0.005f * u, 0.005f * v, 0.2f);
    for (int u = 16; u < 20; ++u) cloud.xyz(u, v) = Eigen::Vector3f(0.005f * u, 0.005f * v, 5.0f);
  }
  const Eigen::AlignedBox3d box(Vec3(-0.1, -0.1, 0), Vec3(2, 2, 1));
  const HeadRegion r = head_region(cloud, box);
  EXPECT_EQ(r.in_box, 120);
  EXPECT_EQ(r.regions, 2);
  EXPECT_EQ(r.points.size(), 80u);
  EXPECT_EQ(r.second, 40);
  EXPECT_INVALID(head_region(cloud, box, 0.0), "link_m");
  // Two regions of comparable size: the fit says so instead of guessing.
  const HeadFit f = fit_head(cloud, box, Vec3(1, 0, 1));
  EXPECT_EQ(f.status, HeadFitStatus::SeveralBlobs);
  EXPECT_NE(f.reason.find("2 connected regions"), std::string::npos) << f.reason;
  EXPECT_INVALID(head_region(OrganizedCloud::unorganized(5), box), "organized");
}

}  // namespace
}  // namespace hemline::head

namespace hemline::head {
namespace {

TEST(RefineThesis, HuberLossResistsOutliersThatPullTheSquaredLoss) {
  Ellipsoid truth;
  truth.center = Vec3(0, 0, 0.3);
  truth.axes = Mat3::Identity();
  truth.a = 0.075;
  truth.b = truth.c = 0.1;
  std::vector<Vec3> pts;
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> U(0, 1);
  for (int i = 1; i < 30; ++i)
    for (int j = 0; j < 60; ++j) {
      const double t = 0.5 * kPi * i / 30, p = 2 * kPi * j / 60;
      Vec3 x(truth.a * std::sin(t) * std::cos(p), truth.b * std::sin(t) * std::sin(p),
             truth.c * std::cos(t));
      if (U(rng) < 0.2) x *= 1.0 + 0.25 * U(rng);  // a fifth of the points: hair up to 2.5 cm
      pts.push_back(truth.center + x);
    }
  const Vec3 pivot = truth.center + truth.b * truth.v();
  Ellipsoid e0 = truth;
  e0.a += 0.008;
  HeadFitOptions o;
  o.generations = 120;
  o.max_points = 100000;
  const Refinement sq = refine_thesis(pts, e0, pivot, o);
  o.loss = HeadLoss::Huber;
  o.huber_m = 0.003;
  const Refinement hu = refine_thesis(pts, e0, pivot, o);
  const double err_sq =
      std::abs(sq.ellipsoid.a - truth.a) + (sq.ellipsoid.center - truth.center).norm();
  const double err_hu =
      std::abs(hu.ellipsoid.a - truth.a) + (hu.ellipsoid.center - truth.center).norm();
  EXPECT_LT(err_hu, 0.5 * err_sq) << "squared " << err_sq << ", huber " << err_hu;
  EXPECT_LT(err_hu, 0.003);
}

}  // namespace
}  // namespace hemline::head
