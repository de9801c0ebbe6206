// The held-up opening detector on analytic depth images (a convex rim ridge and a concave
// valley), its statuses, and the real mug scene of ../shared/data/pcl-kinect-scenes.
#include "hemline/detect/held.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "hemline/core/error.hpp"
#include "hemline/io/pcd.hpp"
#include "test_util.hpp"

using namespace hemline;
using namespace hemline::detect;

namespace {

const Camera& cam() {
  static const Camera c(Intrinsics::from_fov(320, 240, 57, 43), Pose());
  return c;
}

// Depth rises away from a ridge circle (radius 50 px around (110, 120): the rim, nearest the
// camera) and falls towards a valley circle (radius 40 px around (240, 120)).
// A 320 × 240 depth image from its depth function of the pixel's distances to (c1, 120) and
// (c2, 120).
DepthImage two_circles(double c1, double c2, const std::function<double(double, double)>& z) {
  DepthImage d(320, 240, 1.0F);
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 320; ++u)
      d(u, v) = static_cast<float>(z(std::hypot(u - c1, v - 120), std::hypot(u - c2, v - 120)));
  return d;
}

DepthImage rim_and_valley() {
  return two_circles(110, 240, [](double r1, double r2) {
    if (r2 < 60) return 1.0 + 0.003 * (20 - std::abs(r2 - 40));  // the valley where they overlap
    if (r1 < 75) return 0.8 + 0.003 * std::abs(r1 - 50);
    return 1.0;
  });
}

// Two convex ridges 0.8 m away: radius 50 px around (100, 120) and 32 px around (235, 120).
DepthImage two_rings() {
  return two_circles(100, 235, [](double r1, double r2) {
    if (r2 < 50) return 0.8 + 0.003 * std::abs(r2 - 32);
    if (r1 < 75) return 0.8 + 0.003 * std::abs(r1 - 50);
    return 1.0;
  });
}

// A circle of radius 0.08 m in the plane z = 1 around (cx, 0): n points, or an arc of it.
std::vector<Eigen::Vector3d> rim_loop(double cx, int n = 50, double arc = 2 * M_PI) {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) {
    const double a = arc * i / n;
    p.emplace_back(cx + 0.08 * std::cos(a), 0.08 * std::sin(a), 1.0);
  }
  return p;
}

// The mean image column of a detection's selected cycle.
double centre_u(const HeldDetection& h) {
  double s = 0;
  for (const auto& p : h.cycle_px) s += p.x();
  return s / static_cast<double>(h.cycle_px.size());
}

}  // namespace

TEST(FrameConsensus, LoopDisagreementIsTheLargerMeanDistance) {
  const auto whole = rim_loop(0), shifted = rim_loop(0.01);
  EXPECT_LT(loop_disagreement_m(whole, whole), 1e-12);
  // Shifted 1 cm sideways: each circle's points lie 0–1 cm from the other (mean 2/π cm).
  EXPECT_NEAR(loop_disagreement_m(whole, shifted), 0.02 / M_PI, 5e-4);
  EXPECT_DOUBLE_EQ(loop_disagreement_m(whole, shifted), loop_disagreement_m(shifted, whole));
  // A third of the rim closed by its chord (a cycle across a fold): its points lie on the rim,
  // but the rest of the rim is far from it — so the two disagree.
  const auto piece = rim_loop(0, 20, 2 * M_PI / 3);
  EXPECT_GT(loop_disagreement_m(piece, whole), 0.04);
  EXPECT_THROW(loop_disagreement_m(whole, {Eigen::Vector3d::Zero()}), InvalidArgument);
}

TEST(FrameConsensus, TrustsTheLoopMostFramesAgreeWithTheLatestOnTies) {
  // Three frames see the rim, the latest sees a cycle across a fold: the third frame wins.
  const auto piece = rim_loop(0, 20, 2 * M_PI / 3);
  FrameConsensus c = frame_consensus({rim_loop(0), rim_loop(0.002), rim_loop(0.001), piece}, 0.02);
  EXPECT_EQ(c.index, 2);
  EXPECT_EQ(c.support, 3);
  // No two agree: the latest, alone.
  c = frame_consensus({rim_loop(0), rim_loop(0.2), rim_loop(0.4)}, 0.02);
  EXPECT_EQ(c.index, 2);
  EXPECT_EQ(c.support, 1);
  // Two pairs: the later pair's latest.
  c = frame_consensus({rim_loop(0), rim_loop(0.001), rim_loop(0.3), rim_loop(0.301)}, 0.02);
  EXPECT_EQ(c.index, 3);
  EXPECT_EQ(c.support, 2);
  c = frame_consensus({rim_loop(0)}, 0.02);
  EXPECT_EQ(c.index, 0);
  EXPECT_EQ(c.support, 1);
  // A looser tolerance lets the piece agree with the rim (its disagreement is ~5 cm).
  c = frame_consensus({rim_loop(0), piece}, 0.2);
  EXPECT_EQ(c.index, 1);
  EXPECT_EQ(c.support, 2);
}

TEST(FrameConsensus, LookAnswerTakesTheConsensusOnlyWhenEnoughAgree) {
  const auto piece = rim_loop(0, 20, 2 * M_PI / 3);
  // Three of four agree: with consensus_frames 3 their latest (2) is the answer, the piece left
  // out; with 4 the latest frame (the piece) is, alone.
  const std::vector<std::vector<Eigen::Vector3d>> loops{rim_loop(0), rim_loop(0.002),
                                                        rim_loop(0.001), piece};
  LookAnswer a = look_answer(loops, 0.02, 3);
  EXPECT_EQ(a.index, 2);
  EXPECT_EQ(a.agreeing, (std::vector<int>{0, 1, 2}));
  a = look_answer(loops, 0.02, 4);
  EXPECT_EQ(a.index, 3);
  EXPECT_EQ(a.agreeing, (std::vector<int>{3}));
  // Two early frames agree on one cycle, the latest finds another: 2 agreeing outvote it only
  // with consensus_frames ≤ 2.
  const std::vector<std::vector<Eigen::Vector3d>> two{rim_loop(0.3), rim_loop(0.301), rim_loop(0)};
  EXPECT_EQ(look_answer(two, 0.02, 2).index, 1);
  EXPECT_EQ(look_answer(two, 0.02, 3).index, 2);
  EXPECT_THROW(look_answer(two, 0.02, 0), InvalidArgument);
}

TEST(FrameConsensus, BadInputIsNamed) {
  EXPECT_THROW(frame_consensus({}, 0.02), InvalidArgument);
  EXPECT_THROW(frame_consensus({rim_loop(0)}, 0.0), InvalidArgument);
  EXPECT_THROW(frame_consensus({rim_loop(0)}, std::nan("")), InvalidArgument);
  EXPECT_THROW(frame_consensus({{Eigen::Vector3d::Zero()}}, 0.02), InvalidArgument);
  EXPECT_THROW(frame_consensus({rim_loop(0), {Eigen::Vector3d::Zero()}}, 0.02), InvalidArgument);
}

TEST(DetectHeld, FindsTheConvexRimNotTheValley) {
  const HeldDetection h = detect_held(rim_and_valley(), cam());
  ASSERT_EQ(h.status, HeldStatus::Ok) << h.message;
  EXPECT_TRUE(h.search_complete);
  EXPECT_GE(h.cycles, 1U);
  // Without filling the small holes of the thick edge bands, thinning leaves more cycles.
  HeldOptions nofill;
  nofill.fill_holes_px = 0;
  EXPECT_GT(detect_held(rim_and_valley(), cam(), nofill).cycles, h.cycles);
  EXPECT_GT(h.convex_ratio, 0.8);
  // The selected cycle runs along the ridge.
  double worst = 0;
  for (const auto& p : h.cycle_px)
    worst = std::max(worst, std::abs(std::hypot(p.x() - 110.0, p.y() - 120.0) - 50));
  EXPECT_LT(worst, 4) << "px off the ridge";
  // Its 3-D length: a circle of 50 px at 0.8 m.
  const double expected = 2 * M_PI * 50 * 0.8 / cam().intrinsics().fx;
  EXPECT_NEAR(h.length_m, expected, 0.1 * expected);
  EXPECT_GE(h.boundary.size(), 3U);
  ASSERT_GE(h.abcm_points.size(), 10U);
  for (const auto& p : h.abcm_points) EXPECT_NEAR(p.z(), 0.8, 0.02);
  // A length criterion that excludes it: no match, said so.
  HeldOptions o;
  o.expected_length_m = 3 * expected;
  const HeldDetection n = detect_held(rim_and_valley(), cam(), o);
  EXPECT_EQ(n.status, HeldStatus::NoMatch) << n.message;
  // A region of interest around the valley only: no convex cycle.
  o = {};
  o.roi = PixelBox{180, 60, 310, 180};
  EXPECT_NE(detect_held(rim_and_valley(), cam(), o).status, HeldStatus::Ok);
  // The depth window and the exclusion mask (e.g. the robot's pixels) drop the ridge too.
  o = {};
  o.max_depth_m = 0.75;
  EXPECT_EQ(detect_held(rim_and_valley(), cam(), o).status, HeldStatus::NoCycle);
  BinaryImage robot(320, 240, 0);
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 180; ++u) robot(u, v) = 1;
  EXPECT_NE(detect_held(rim_and_valley(), cam(), {}, &robot).status, HeldStatus::Ok);
}

TEST(DetectHeld, RoiEdgesEqualTheWholeImagesInsideTheRoi) {
  // The detector computes edges on the ROI's crop only; inside the ROI they must be the
  // whole-image edges (the crop's margin covers every neighbourhood).
  const DepthImage d = rim_and_valley();
  const BinaryImage whole = vision::depth_normal_edges(d, cam());
  for (const PixelBox& b :
       {PixelBox{40, 50, 190, 200}, PixelBox{0, 0, 120, 100}, PixelBox{200, 100, 320, 240}}) {
    HeldOptions o;
    o.roi = b;
    o.fill_holes_px = 0;
    const HeldDetection h = detect_held(d, cam(), o);
    int differ = 0, set = 0;
    for (int v = 0; v < 240; ++v)
      for (int u = 0; u < 320; ++u) {
        const bool in = u >= b.u0 && u < b.u1 && v >= b.v0 && v < b.v1;
        differ += h.edges(u, v) != (in ? whole(u, v) : 0);
        set += h.edges(u, v);
      }
    EXPECT_EQ(differ, 0) << b.u0 << " " << b.v0;
    EXPECT_GT(set, 100);
  }
}

TEST(DetectHeld, ClosingGapsBridgesABrokenRim) {
  // The ridge's edge band cut by a 3 px wide gap (via the exclusion mask) across its whole
  // width: no cycle; grown by 2 px before thinning, the rim closes again.
  BinaryImage gap(320, 240, 0);
  for (int v = 119; v <= 121; ++v)
    for (int u = 140; u < 200; ++u) gap(u, v) = 1;
  HeldOptions o;
  o.roi = PixelBox{20, 30, 200, 210};
  const HeldDetection broken = detect_held(rim_and_valley(), cam(), o, &gap);
  EXPECT_NE(broken.status, HeldStatus::Ok) << broken.cycles << " cycles";
  o.close_gaps_px = 2;
  const HeldDetection closed = detect_held(rim_and_valley(), cam(), o, &gap);
  ASSERT_EQ(closed.status, HeldStatus::Ok) << closed.message;
  EXPECT_GT(closed.convex_ratio, 0.8);
  o.close_gaps_px = -1;
  EXPECT_INVALID(detect_held(rim_and_valley(), cam(), o), "close gaps");
}

TEST(DetectHeld, LengthWeightPrefersTheCycleOfTheExpectedLength) {
  // Two convex ridges: radius 50 px around (100, 120) and 32 px around (235, 120), both 0.8 m
  // away; the expected length is the larger one's, the smaller is within the ±50 % tolerance.
  const DepthImage d = two_rings();
  HeldOptions o;
  o.expected_length_m = 2 * M_PI * 50 * 0.8 / cam().intrinsics().fx;
  o.length_weight = 1.0;
  const HeldDetection w = detect_held(d, cam(), o);
  ASSERT_EQ(w.status, HeldStatus::Ok) << w.message;
  EXPECT_NEAR(centre_u(w), 100, 5);
  EXPECT_NEAR(w.length_m, o.expected_length_m, 0.1 * o.expected_length_m);
  // Without the weight the better ratio decides, whichever ring that is; both are convex.
  o.length_weight = 0;
  const HeldDetection plain = detect_held(d, cam(), o);
  ASSERT_EQ(plain.status, HeldStatus::Ok) << plain.message;
  EXPECT_GE(plain.convex_ratio, w.convex_ratio);
  o.length_weight = -1;
  EXPECT_INVALID(detect_held(d, cam(), o), "length weight");
}

TEST(LoopShape, OpennessAndFacingOfKnownLoops) {
  // A circle of radius 0.1 m 1 m in front of the eye, centred on the view ray: facing and round.
  auto circle = [](double tilt, double squash) {
    std::vector<Eigen::Vector3d> p;
    for (int i = 0; i < 72; ++i) {
      const double a = 2 * M_PI * i / 72;
      const Eigen::Vector3d q(0.1 * std::cos(a), 0.1 * squash * std::sin(a), 0);
      p.push_back(Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()) * q + Eigen::Vector3d(0, 0, 1));
    }
    return p;
  };
  const Eigen::Vector3d eye = Eigen::Vector3d::Zero();
  const LoopShape round = loop_shape(circle(0, 1), eye);
  EXPECT_NEAR(round.openness, 1, 1e-9);
  EXPECT_NEAR(round.facing, 1, 1e-9);
  // Tilted by 60° about the x axis: its normal makes 60° with the ray.
  const LoopShape tilted = loop_shape(circle(M_PI / 3, 1), eye);
  EXPECT_NEAR(tilted.facing, 0.5, 1e-9);
  EXPECT_NEAR(tilted.openness, 1, 1e-9);
  // Squashed to a slit a tenth as wide; edge-on (tilted 90°).
  EXPECT_NEAR(loop_shape(circle(0, 0.1), eye).openness, 0.1, 1e-9);
  EXPECT_NEAR(loop_shape(circle(M_PI / 2, 1), eye).facing, 0, 1e-9);
  // Bad input is named.
  EXPECT_INVALID(loop_shape({{0, 0, 1}, {1, 0, 1}}, eye), ">= 3 points");
  auto bad = circle(0, 1);
  bad[5].y() = std::nan("");
  EXPECT_INVALID(loop_shape(bad, eye), "point 5");
}

TEST(DetectHeld, MinFacingSkipsCyclesWhosePointsAreEdgeOn) {
  // Two convex ridges of radius 40 px: around (100, 120) at 0.8 m (its plane faces the camera),
  // and around (235, 120) on a plane tilted in depth by 6 mm per image row (about 60° from
  // facing: |cos| ≈ 0.45); the background 1.5 m away.
  DepthImage tilted = two_circles(100, 235, [](double r1, double) {
    if (r1 < 60) return 0.8 + 0.003 * std::abs(r1 - 40);
    return 1.5;
  });
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 320; ++u) {
      const double r2 = std::hypot(u - 235, v - 120);
      if (r2 < 60)
        tilted(u, v) = static_cast<float>(0.8 + 0.006 * (v - 120) + 0.003 * std::abs(r2 - 40));
    }
  HeldOptions o;
  const HeldDetection all = detect_held(tilted, cam(), o);
  ASSERT_EQ(all.status, HeldStatus::Ok) << all.message;
  const HeldDetection::Candidate *flat = nullptr, *steep = nullptr;
  for (const auto& c : all.candidates) {
    double s = 0;
    for (const auto& p : c.points) s += cam().project_world(p).x();
    const double u = s / static_cast<double>(c.points.size());
    if (std::abs(u - 100) < 5) flat = &c;
    if (std::abs(u - 235) < 5) steep = &c;
  }
  ASSERT_TRUE(flat && steep) << all.candidates.size() << " candidates";
  EXPECT_GT(flat->facing, 0.95);
  EXPECT_GT(steep->facing, 0.3);
  EXPECT_LT(steep->facing, 0.6);
  // Expecting the tilted ring's 3-D length (the flat one is within the tolerance too) and ranking
  // by length, the tilted ring wins — unless its points must face the camera.
  o.expected_length_m = steep->length_m;
  o.length_tolerance = 0.9;
  o.length_weight = 5;
  const HeldDetection by_length = detect_held(tilted, cam(), o);
  ASSERT_EQ(by_length.status, HeldStatus::Ok) << by_length.message;
  EXPECT_NEAR(centre_u(by_length), 235, 5);
  o.min_facing = 0.8;
  const HeldDetection facing = detect_held(tilted, cam(), o);
  ASSERT_EQ(facing.status, HeldStatus::Ok) << facing.message;
  EXPECT_NEAR(centre_u(facing), 100, 5);
  EXPECT_NEAR(facing.candidates[static_cast<std::size_t>(facing.selected)].facing, flat->facing,
              1e-12);
  // Nothing off the camera's axis faces it squarely: no match, and the message says why.
  o.min_facing = 1.0;
  const HeldDetection none = detect_held(tilted, cam(), o);
  EXPECT_EQ(none.status, HeldStatus::NoMatch);
  EXPECT_NE(none.message.find("facing the camera < 1 not considered"), std::string::npos)
      << none.message;
  o.min_facing = 1.5;
  EXPECT_INVALID(detect_held(tilted, cam(), o), "min facing");
}

TEST(DetectHeld, CandidatesRecordWhyTheSelectedCycleWon) {
  // Two convex ridges (radius 50 px and 32 px, 0.8 m away); the expected length is the larger's,
  // with a tolerance of 20 % the smaller is a candidate that fails the length test.
  const DepthImage d = two_rings();
  HeldOptions o;
  const double big = 2 * M_PI * 50 * 0.8 / cam().intrinsics().fx,
               small = 2 * M_PI * 32 * 0.8 / cam().intrinsics().fx;
  o.expected_length_m = big;
  o.length_tolerance = 0.2;
  const HeldDetection h = detect_held(d, cam(), o);
  ASSERT_EQ(h.status, HeldStatus::Ok) << h.message;
  ASSERT_GE(h.candidates.size(), 2U);
  ASSERT_GE(h.selected, 0);
  ASSERT_LT(h.selected, static_cast<int>(h.candidates.size()));
  const HeldDetection::Candidate& won = h.candidates[static_cast<std::size_t>(h.selected)];
  EXPECT_TRUE(won.length_ok);
  EXPECT_EQ(won.length_m, h.length_m);
  EXPECT_EQ(won.convex_ratio, h.convex_ratio);
  int near_small = 0;
  for (const auto& c : h.candidates) {
    EXPECT_FALSE(c.points.empty());
    // The length test is the tolerance's; lengths within 10 % of the rings' circumferences.
    EXPECT_EQ(c.length_ok, std::abs(c.length_m / big - 1) <= 0.2);
    if (std::abs(c.length_m / small - 1) < 0.1) {
      ++near_small;
      EXPECT_FALSE(c.length_ok);
      EXPECT_EQ(c.convex_ratio, 0.0);  // not ranked
    }
    // Points in the world (= camera) frame, on one of the two rings at 0.8 m (median depth).
    for (const auto& p : c.points) EXPECT_NEAR(p.z(), 0.8, 0.02);
  }
  EXPECT_GE(near_small, 1);
  // The JSON carries them too.
  const std::string js = to_json(h);
  EXPECT_NE(js.find("\"candidates\""), std::string::npos);
  EXPECT_NE(js.find("\"selected\": " + std::to_string(h.selected)), std::string::npos);
}

// A narrow opening: a lip 0.8 m away around a stadium (the segment u = 100…220, v = 120,
// widened by 6 px), a far interior (0.9 m) 12 px wide, the outside falling away as a parabola.
DepthImage narrow_slit() {
  DepthImage d(320, 240);
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 320; ++u) {
      const double r = std::hypot(u - std::clamp(u, 100, 220), v - 120.0);
      d(u, v) = static_cast<float>(r < 6 ? 0.9 : std::min(0.8 + 0.0005 * (r - 6) * (r - 6), 1.0));
    }
  return d;
}

TEST(DetectHeld, ExtraEdgeSettingsKeepANarrowOpeningThickEdgesClose) {
  const DepthImage d = narrow_slit();
  HeldOptions thick;  // the held trial's edges: normals over ±3 px, cosine 0.8
  thick.edges.normal_range = 3;
  thick.edges.threshold = 0.8;
  const HeldDetection t = detect_held(d, cam(), thick);
  EXPECT_EQ(t.status, HeldStatus::NoCycle) << t.message;  // the two sides' bands merge
  HeldOptions fine;                                       // the thesis's defaults: ±2 px, 0.89
  const HeldDetection f = detect_held(d, cam(), fine);
  ASSERT_EQ(f.status, HeldStatus::Ok) << f.message;
  // Both: the thick setting's pass finds nothing, the fine one's cycle is selected, and the
  // result is the fine setting's alone (its pictures too).
  HeldOptions both = thick;
  both.extra_edges = {fine.edges};
  const HeldDetection b = detect_held(d, cam(), both);
  ASSERT_EQ(b.status, HeldStatus::Ok) << b.message;
  EXPECT_EQ(b.edge_setting, 1);
  ASSERT_GE(b.selected, 0);
  EXPECT_EQ(b.candidates[static_cast<std::size_t>(b.selected)].edge_setting, 1);
  EXPECT_EQ(b.cycle_px, f.cycle_px);
  EXPECT_EQ(b.length_m, f.length_m);
  EXPECT_EQ(b.cycles, t.cycles + f.cycles);
  EXPECT_EQ(b.edges.pixels(), f.edges.pixels());
  // The stadium's perimeter, 2 · 120 px + 2π · 6 px, at 0.8 m.
  const double perimeter = (240 + 2 * M_PI * 6) * 0.8 / cam().intrinsics().fx;
  EXPECT_NEAR(b.length_m, perimeter, 0.1 * perimeter);
  EXPECT_NE(to_json(b).find("\"edge_setting\": 1"), std::string::npos);
  // A setting that repeats the first adds its candidates again and changes nothing else.
  HeldOptions twice = fine;
  twice.extra_edges = {fine.edges};
  const HeldDetection w = detect_held(d, cam(), twice);
  EXPECT_EQ(w.cycle_px, f.cycle_px);
  EXPECT_EQ(w.candidates.size(), 2 * f.candidates.size());
  EXPECT_EQ(w.edge_setting, 0);  // ties: the first
  both.extra_edges[0].threshold = 1.5;
  EXPECT_INVALID(detect_held(d, cam(), both), "extra edge setting 0");
}

TEST(CycleDepths, TheViterbiChoiceIsTheBruteForceOptimum) {
  // Random depth images (some pixels without depth) and short closed chains: the chosen depths
  // are one of each pixel's nearest depths within r0 … r1, and their cost (the depth changes
  // along the cycle, closing pair included, + 1 mm per pixel and radius step) is the least of
  // all K^n choices.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> zr(0.5F, 1.5F);
  std::uniform_int_distribution<int> pos(3, 16);
  for (int trial = 0; trial < 40; ++trial) {
    DepthImage d(20, 20);
    for (auto& z : d.pixels())
      z = rng() % 5 == 0 ? std::numeric_limits<float>::quiet_NaN() : zr(rng);
    const int n = 3 + trial % 5, r0 = trial % 2, r1 = r0 + 1 + trial % 3;
    std::vector<Eigen::Vector2i> chain;
    for (int k = 0; k < n; ++k) chain.emplace_back(pos(rng), pos(rng));
    const std::vector<float> got = cycle_depths(d, chain, r0, r1);
    ASSERT_EQ(got.size(), chain.size());
    const int K = r1 - r0 + 1;
    auto nearest_z = [&](const Eigen::Vector2i& p, int r) {
      float best = std::numeric_limits<float>::infinity();
      for (int v = p.y() - r; v <= p.y() + r; ++v)
        for (int u = p.x() - r; u <= p.x() + r; ++u)
          if (d.contains(u, v) && d(u, v) < best) best = d(u, v);
      return best;
    };
    // The pixels with a depth within r1 (a pixel without any keeps NaN).
    std::vector<int> at;
    for (int k = 0; k < n; ++k) {
      if (std::isfinite(nearest_z(chain[k], r1)))
        at.push_back(k);
      else
        EXPECT_TRUE(std::isnan(got[k]));
    }
    const int m = static_cast<int>(at.size());
    if (m == 0) continue;
    auto cost = [&](const std::vector<int>& st) {
      double c = 0;
      for (int i = 0; i < m; ++i) {
        const double z = nearest_z(chain[at[i]], r0 + st[i]);
        if (!std::isfinite(z)) return std::numeric_limits<double>::infinity();
        c += 0.001 * st[i] + std::abs(z - nearest_z(chain[at[(i + 1) % m]], r0 + st[(i + 1) % m]));
      }
      return c;
    };
    double best = std::numeric_limits<double>::infinity();
    std::vector<int> st(m, 0);
    for (int code = 0; code < static_cast<int>(std::pow(K, m)); ++code) {
      for (int i = 0, c = code; i < m; ++i, c /= K) st[i] = c % K;
      best = std::min(best, cost(st));
    }
    // The chosen depths as states (the smallest radius giving each depth).
    std::vector<int> chosen(m, -1);
    for (int i = 0; i < m; ++i)
      for (int j = K - 1; j >= 0; --j)
        if (nearest_z(chain[at[i]], r0 + j) == got[at[i]]) chosen[i] = j;
    for (int i = 0; i < m; ++i) ASSERT_GE(chosen[i], 0) << "not a nearest depth, trial " << trial;
    EXPECT_NEAR(cost(chosen), best, 1e-9) << "trial " << trial;
  }
  // One radius: the thesis's p*, the nearest depth within it.
  DepthImage d(10, 10, 1.0F);
  d(5, 5) = 0.5F;
  const std::vector<Eigen::Vector2i> chain{{3, 3}, {4, 3}, {5, 3}};
  EXPECT_EQ(cycle_depths(d, chain, 1, 1), (std::vector<float>{1.0F, 1.0F, 1.0F}));
  EXPECT_EQ(cycle_depths(d, chain, 2, 2), (std::vector<float>{0.5F, 0.5F, 0.5F}));
  EXPECT_INVALID(cycle_depths(d, chain, 2, 1), "cycle_depths");
  EXPECT_INVALID(cycle_depths(d, chain, -1, 1), "cycle_depths");
}

TEST(CycleDepths, KeepsTheLipNotAFoldInFront) {
  // A chain along v = 10 over a far surface (1.0 m) beside a lip (0.8 m), 2 px away at its ends
  // (u < 20, u ≥ 40) and 3 px away between them; a fold in front (0.5 m), 5 px away, under
  // u = 25 … 28.
  DepthImage d(60, 30, 1.0F);
  for (int u = 0; u < 60; ++u) d(u, u >= 20 && u < 40 ? 7 : 8) = 0.8F;
  for (int u = 25; u <= 28; ++u) d(u, 15) = 0.5F;
  std::vector<Eigen::Vector2i> chain;
  for (int u = 10; u < 50; ++u) chain.emplace_back(u, 10);
  // p* within 2 px (a square): the far surface for u = 22 … 37.
  const std::vector<float> two = cycle_depths(d, chain, 2, 2);
  for (std::size_t k = 0; k < chain.size(); ++k)
    EXPECT_EQ(two[k], chain[k].x() >= 22 && chain[k].x() < 38 ? 1.0F : 0.8F) << chain[k].x();
  // Radii 2 … 6 along the cycle: the lip all along, not the fold.
  for (float z : cycle_depths(d, chain, 2, 6)) EXPECT_EQ(z, 0.8F);
  // Nearest within 5 px, pixel by pixel, takes the fold where it reaches (u = 20 … 33).
  const std::vector<float> five = cycle_depths(d, chain, 5, 5);
  EXPECT_EQ(std::count(five.begin(), five.end(), 0.5F), 14);
}

TEST(DetectHeld, DepthRadiusPutsTheOutputOnTheNearLip) {
  // A convex lip (radius 50 px, 0.8 m, rising to 0.818 m at 44 px) in front of a far surface
  // (1.1 m; 1.0 m inside): the inner part of its edge band (< 53 px) is masked, so the skeleton
  // runs ~3–4 px outside the lip, where the depth within 2 px is the far surface's.
  DepthImage d(320, 240);
  BinaryImage mask(320, 240, 0);
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 320; ++u) {
      const double r = std::hypot(u - 160.0, v - 120.0);
      d(u, v) = static_cast<float>(r > 50 ? 1.1 : r >= 44 ? 0.8 + 0.003 * (50 - r) : 1.0);
      mask(u, v) = r < 53;
    }
  HeldOptions o;
  o.search_radius = 5;  // the convexity test reaches the lip …
  o.side_offset = 7;
  o.depth_radius = 2;  // … the 3-D points do not
  const HeldDetection off = detect_held(d, cam(), o, &mask);
  ASSERT_EQ(off.status, HeldStatus::Ok) << off.message;
  int far = 0;
  for (const auto& p : off.abcm_points) far += p.z() > 0.95;
  EXPECT_GT(far, static_cast<int>(off.abcm_points.size()) / 2) << "of " << off.abcm_points.size();
  for (int r : {-1, 6}) {  // -1: the search radius, 5
    o.depth_radius = r;
    const HeldDetection on = detect_held(d, cam(), o, &mask);
    ASSERT_EQ(on.status, HeldStatus::Ok) << on.message;
    // The selection does not use it: the same cycle, length and candidates.
    EXPECT_EQ(on.cycle_px, off.cycle_px);
    EXPECT_EQ(on.length_m, off.length_m);
    ASSERT_GE(on.abcm_points.size(), 10U);
    for (const auto& p : on.abcm_points) EXPECT_NEAR(p.z(), 0.8, 0.02) << r;
    for (const auto& p : on.boundary) EXPECT_NEAR(p.z(), 0.8, 0.02) << r;
  }
  o.depth_radius = -2;
  EXPECT_INVALID(detect_held(d, cam(), o), "depth radius");
}

TEST(DetectHeld, FlatSceneHasNoCycleAndLimitsAreReported) {
  const HeldDetection h = detect_held(DepthImage(320, 240, 1.0F), cam());
  EXPECT_EQ(h.status, HeldStatus::NoCycle) << h.message;
  HeldOptions o;
  o.fill_holes_px = 0;  // 3 cycles
  o.limits.max_cycles = 1;
  const HeldDetection l = detect_held(rim_and_valley(), cam(), o);
  EXPECT_FALSE(l.search_complete);
  EXPECT_INVALID(detect_held(DepthImage(10, 10, 1.0F), cam()), "10 x 10");
  o = {};
  o.min_convex_ratio = 2;
  EXPECT_INVALID(detect_held(rim_and_valley(), cam(), o), "[0, 1]");
  o = {};
  o.fill_holes_px = -1;
  EXPECT_INVALID(detect_held(rim_and_valley(), cam(), o), "fill holes");
  o = {};
  o.max_depth_m = -1;
  EXPECT_INVALID(detect_held(rim_and_valley(), cam(), o), "max depth");
  const BinaryImage wrong(10, 10, 0);
  EXPECT_INVALID(detect_held(rim_and_valley(), cam(), {}, &wrong), "exclusion mask");
}

TEST(DetectHeld, RealMugScene) {
  HEMLINE_REQUIRE_SHARED_DATA(data);
  const auto f = data / "pcl-kinect-scenes" / "table_scene_mug_stereo_textured.pcd";
  if (!std::filesystem::exists(f)) GTEST_SKIP() << f << " absent";
  const OrganizedCloud c = io::read_pcd(f);
  ASSERT_EQ(c.width(), 640);
  // The cloud is in the camera frame: its z is the depth; a 525 px focal length (PCL's default).
  DepthImage d(640, 480, std::nanf(""));
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3f& p = c.xyz()[static_cast<std::size_t>(v) * 640 + u];
      if (p.allFinite()) d(u, v) = p.z();
    }
  Intrinsics K;
  K.width = 640, K.height = 480, K.fx = K.fy = 525, K.cx = 319.5, K.cy = 239.5;
  HeldOptions o;
  o.expected_length_m = 0.12;  // the handle's hole, roughly
  const HeldDetection h = detect_held(d, Camera(K, Pose()), o);
  int edges = 0;
  for (auto e : h.edges.pixels()) edges += e;
  std::printf(
      "mug scene: %d edge px, skeleton graph %d vertices / %d edges (%d pre-filtered), %zu "
      "cycles (complete %d), status %s, selected cycle %zu px, convex ratio %.2f, length "
      "%.3f m, %.1f ms\n",
      edges, h.graph_vertices, h.graph_edges, h.prefiltered_edges, h.cycles,
      h.search_complete ? 1 : 0, to_string(h.status), h.cycle_px.size(), h.convex_ratio, h.length_m,
      h.total_ms);
  if (!h.cycle_px.empty()) {
    Eigen::Vector2i lo = h.cycle_px[0], hi = h.cycle_px[0];
    for (const auto& p : h.cycle_px) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    std::printf("mug scene: selected cycle spans u %d..%d, v %d..%d\n", lo.x(), hi.x(), lo.y(),
                hi.y());
  }
  EXPECT_GT(edges, 1000);
  EXPECT_GT(h.graph_edges, 0);
  // With a region of interest around the handle (as the robot's hand would give it).
  o.roi = PixelBox{420, 260, 500, 370};
  const HeldDetection r = detect_held(d, Camera(K, Pose()), o);
  std::printf(
      "mug scene, ROI around the handle: %zu cycles (complete %d), status %s, cycle %zu px, "
      "convex ratio %.2f, length %.3f m\n",
      r.cycles, r.search_complete ? 1 : 0, to_string(r.status), r.cycle_px.size(), r.convex_ratio,
      r.length_m);
  if (!r.cycle_px.empty()) {
    Eigen::Vector2i lo = r.cycle_px[0], hi = r.cycle_px[0];
    for (const auto& p : r.cycle_px) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    std::printf("  spans u %d..%d, v %d..%d\n", lo.x(), hi.x(), lo.y(), hi.y());
  }
  // The same with depth jumps splitting the surfaces (one-pixel occluding boundaries).
  o.edges.jump_factor = 0.02;
  const HeldDetection j = detect_held(d, Camera(K, Pose()), o);
  int jump_edges = 0, roi_edges = 0;
  for (auto e : j.edges.pixels()) jump_edges += e;
  for (auto e : r.edges.pixels()) roi_edges += e;
  std::printf(
      "mug scene, ROI, jump factor 0.02: %d edge px (plain %d), %zu cycles, status %s, cycle %zu "
      "px, convex ratio %.2f, length %.3f m\n",
      jump_edges, roi_edges, j.cycles, to_string(j.status), j.cycle_px.size(), j.convex_ratio,
      j.length_m);
  EXPECT_LT(jump_edges, roi_edges);  // jumps make thin boundaries, not bands
}
