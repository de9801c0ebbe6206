// Spread-garment detection: templates, opening search (F terms), segment errors, the full
// detector on simulated scenes (one per category) and its statuses for bad scenes.
#include "hemline/detect/spread.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "hemline/core/error.hpp"
#include "hemline/detect/initial_models.hpp"
#include "hemline/sim/workcell.hpp"
#include "hemline/task/spread_study.hpp"
#include "hemline/topology/curves.hpp"
#include "test_util.hpp"

using namespace hemline;
using namespace hemline::detect;

namespace {

const char* kPants = R"({"format": "hemline-garment-template", "version": 1, "category": "p",
  "polygon": [[0,0],[0.13,0],[0.15,0.37],[0.17,0],[0.3,0],[0.3,0.55],[0,0.55]],
  "openings": [{"name": "l", "from": 0, "to": 1}, {"name": "r", "from": 3, "to": 4},
               {"name": "w", "from": 5, "to": 6}],
  "skeleton": {"center": [0.15, 0.46], "ends": [[0.065, 0], [0.235, 0], [0.15, 0.55]]}})";

std::string with(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return s.replace(p, from.size(), to);
}

sim::KinectCapture capture(const sim::SceneDescription& scene) {
  sim::Workcell w(scene, 1);
  sim::KinectCapture c;
  w.capture(7, c);
  return c;
}

SpreadDetectorOptions known_table() {
  SpreadDetectorOptions o;
  o.table = vision::Plane{};  // z = 0, from the calibration
  return o;
}

}  // namespace

TEST(GarmentTemplate, ParsesAndRejectsBadFiles) {
  const GarmentTemplate t = parse_template(kPants, "pants.json");
  EXPECT_EQ(t.category, "p");
  ASSERT_EQ(t.openings.size(), 3U);
  EXPECT_EQ(t.openings[2].from, 5);
  EXPECT_INVALID(parse_template("{", "x.json"), "x.json: malformed JSON");
  EXPECT_INVALID(parse_template(with(kPants, "\"version\": 1", "\"version\": 2"), "x.json"),
                 "version");
  EXPECT_INVALID(
      parse_template(with(kPants, "\"category\"", "\"colour\": 1, \"category\""), "x.json"),
      "unknown key 'colour'");
  EXPECT_INVALID(parse_template(with(kPants,
                                     "[[0,0],[0.13,0],[0.15,0.37],[0.17,0],[0.3,0],[0.3,"
                                     "0.55],[0,0.55]]",
                                     "[[0,0.55],[0.3,0.55],[0.3,0],[0.17,0],[0.15,0.37],[0.13,0],"
                                     "[0,0]]"),
                                "x.json"),
                 "counterclockwise");
  EXPECT_INVALID(parse_template(with(kPants, "\"from\": 5", "\"from\": 9"), "x.json"),
                 "opening 'w' vertices 9 -> 6");
  EXPECT_INVALID(parse_template(with(kPants, "[0.15, 0.55]]", "[0.15, 0.55], [0, 0]]"), "x.json"),
                 "4 ends for 3 openings");
  EXPECT_INVALID(parse_template(with(kPants, "\"name\": \"r\"", "\"name\": \"l\""), "x.json"),
                 "used twice");
  EXPECT_INVALID(parse_template(with(kPants, "[0.3,0]", "[0.3,\"a\"]"), "x.json"), "polygon[4]");
  EXPECT_INVALID(read_template("/nonexistent/t.json"), "cannot open");
}

TEST(GarmentTemplate, ShippedTemplatesAreValid) {
  const auto all = all_templates();
  EXPECT_EQ(all.size(), 7U);
  const auto thesis = thesis_templates();
  ASSERT_EQ(thesis.size(), 3U);
  EXPECT_EQ(thesis[0].openings.size(), 2U);  // leg warmer
  EXPECT_EQ(thesis[1].openings.size(), 3U);  // pants
  EXPECT_EQ(thesis[2].openings.size(), 4U);  // sweater
  EXPECT_EQ(templates_by_name("pants,skirt").size(), 2U);
  EXPECT_EQ(templates_by_name("all").size(), 7U);
  EXPECT_INVALID(templates_by_name("pants,trousers"), "trousers.json: cannot open");
  EXPECT_INVALID(templates_by_name("pants,"), "empty name");
}

TEST(FindOpenings, TemplateOnItselfHasZeroCost) {
  const GarmentTemplate t = parse_template(kPants, "pants");
  // The polygon: the template rotated, scaled, moved and started at another vertex.
  Polygon2 p;
  const Eigen::Rotation2Dd R(0.8);
  const int shift = 2, n = static_cast<int>(t.polygon.size());
  for (int i = 0; i < n; ++i)
    p.push_back(2.5 * (R * t.polygon[(i + shift) % n]) + Eigen::Vector2d(4, -1));
  const TurningMatch m = match_turning(turning_function(p), turning_function(t.polygon));
  EXPECT_NEAR(m.distance, 0, 1e-9);
  const auto found = find_openings(p, t, m);
  ASSERT_EQ(found.size(), 3U);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(found[k].from, (t.openings[k].from - shift + n) % n) << t.openings[k].name;
    EXPECT_EQ(found[k].to, (t.openings[k].to - shift + n) % n) << t.openings[k].name;
    EXPECT_NEAR(found[k].f_arc, 0, 1e-9);
    EXPECT_NEAR(found[k].f_dist, 0, 1e-9);
    EXPECT_NEAR(found[k].f_orient, 0, 1e-6);
    EXPECT_NEAR(found[k].f_length, 0, 1e-9);
  }
}

TEST(FindOpenings, CostTermsOnAHandBuiltCase) {
  // Template: unit square, opening = bottom edge. Polygon: the square with its bottom edge split
  // by a vertex pushed out by 1 % of the perimeter (outlying threshold 1 %: still linear).
  GarmentTemplate t;
  t.category = "sq";
  t.polygon = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  t.openings = {{"bottom", 0, 1}};
  t.skeleton_ends = {{0.5, 0}};
  t.validate("t");
  const Polygon2 p{{0, 0}, {0.5, -0.03}, {1, 0}, {1, 1}, {0, 1}};
  TurningMatch m;  // identity alignment: u = 0, φ = 0
  OpeningSearchOptions o;
  o.outlying_threshold = 0.01;
  auto f = find_openings(p, t, m, o);
  ASSERT_EQ(f.size(), 1U);
  EXPECT_EQ(f[0].from, 0);
  EXPECT_EQ(f[0].to, 2);  // 0.03 / perimeter 4.06 < 1 %: the split edge is one segment
  EXPECT_NEAR(f[0].f_orient, 0, 1e-12);
  // F_length compares lengths on unit perimeters (eq. 4.14): chord 1 of 4.0018 vs 1 of 4.
  const double P = perimeter(p);
  EXPECT_NEAR(f[0].f_length, 1 - 4 / P, 1e-12);
  EXPECT_NEAR(f[0].f_dist, 0, 1e-2);  // the dent moves the centroid and the scale slightly
  EXPECT_NEAR(f[0].f_arc, 0, 1e-3);
  o.outlying_threshold = 0.001;  // now the bent edge is not linear: a single edge wins
  f = find_openings(p, t, m, o);
  EXPECT_EQ(f[0].to - f[0].from, 1);
}

TEST(SegmentErrors, PairsByPositionAndMeasures) {
  const std::vector<NamedSegment> truth{{"a", {0, 0, 0}, {1, 0, 0}}, {"b", {0, 5, 0}, {1, 5, 0}}};
  const std::vector<NamedSegment> det{{"x", {0, 5.1, 0}, {1, 5.1, 0}},
                                      {"y", {0, 0, 0}, {0.9, 0.9 * std::tan(0.1), 0}}};
  const auto e = segment_errors(det, truth);
  ASSERT_EQ(e.size(), 2U);
  EXPECT_EQ(e[0].detected, "x");
  EXPECT_EQ(e[0].truth, "b");
  EXPECT_NEAR(e[0].position_m, 0.1, 1e-12);
  EXPECT_NEAR(e[0].length_m, 0, 1e-12);
  EXPECT_EQ(e[1].truth, "a");
  EXPECT_NEAR(e[1].orientation_deg, 0.1 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(e[1].length_signed_m, 0.9 / std::cos(0.1) - 1, 1e-12);
}

// One scene per category: the category, and the openings within the thesis's mean errors on
// the multicoloured table (18.9 mm, 10.6 mm, 6.1 degrees; Table 4.2) — the default detector
// (GrabCut at half resolution) has means of 2.8–5.6 mm, 3.6–8.4 mm, 1.3–1.9 degrees.
TEST(DetectSpread, FindsTheOpeningsOfSimulatedGarments) {
  const auto set = task::spread_test_set();
  for (const char* id : {"leg_warmer-size1-pose1-black", "pants-size1-pose2-black",
                         "sweater-size1-pose1-multicoloured"}) {
    const task::SpreadScene* sc = nullptr;
    for (const auto& s : set)
      if (s.id == id) sc = &s;
    ASSERT_NE(sc, nullptr) << id;
    sim::Workcell w(sc->scene, 1);
    sim::KinectCapture c;
    w.capture(3, c);
    const SpreadDetection d = detect_spread(c.frame, known_table());
    ASSERT_EQ(d.status, SpreadStatus::Ok) << id << ": " << d.message;
    EXPECT_EQ(d.category, sc->category) << id;
    std::vector<NamedSegment> det, truth;
    for (const auto& o : d.openings) det.push_back({o.name, o.a, o.b});
    for (const auto& t : task::spread_truth(w)) truth.push_back({t.name, t.a, t.b});
    ASSERT_EQ(det.size(), truth.size());
    for (const auto& e : segment_errors(det, truth)) {
      EXPECT_EQ(e.detected == e.truth || sc->category == "leg_warmer", true)
          << id << ": " << e.detected << " paired with " << e.truth;
      EXPECT_LT(e.position_m, 0.0189) << id << " " << e.truth;
      EXPECT_LT(e.length_m, 0.0106) << id << " " << e.truth;
      EXPECT_LT(e.orientation_deg, 6.1) << id << " " << e.truth;
    }
    // Boundary components 1 cm high with ABCM points 1 cm apart; a skeleton end per opening.
    for (const auto& o : d.openings) {
      ASSERT_EQ(o.rectangle.size(), 4U);
      EXPECT_NEAR((o.rectangle[3] - o.rectangle[0]).norm(), 0.01, 1e-12);
      for (std::size_t k = 0; k < o.abcm_points.size(); ++k)
        EXPECT_NEAR((o.abcm_points[(k + 1) % o.abcm_points.size()] - o.abcm_points[k]).norm(), 0.01,
                    0.0031);
    }
    EXPECT_EQ(d.skeleton_ends.size(), d.openings.size());
    EXPECT_NEAR(d.skeleton_center.z(), 0.005, 1e-9);
    // The initial ABCMs and Active Skeleton Model (5.3.1, Fig. 5.7).
    InitialModels m = initial_models(d);
    ASSERT_EQ(m.abcms.size(), d.openings.size());
    ASSERT_EQ(m.skeleton.branches.size(), d.openings.size());
    for (std::size_t k = 0; k < m.abcms.size(); ++k) {
      const auto loop = m.abcms[k].points(m.system);
      EXPECT_EQ(loop.size(), d.openings[k].abcm_points.size());
      const Eigen::Vector3d mid = 0.5 * (d.openings[k].a + d.openings[k].b);
      EXPECT_GT(topology::area_vector(loop).dot(d.skeleton_center - mid), 0)
          << id << " " << d.openings[k].name << ": area vector must point into the garment";
      const auto& branch = m.skeleton.branches[k];
      EXPECT_NEAR((m.system.points()[branch.back()] - d.skeleton_ends[k]).norm(), 0, 1e-12);
    }
    m.system.project(10);
    for (const auto& p : m.system.points()) EXPECT_TRUE(p.allFinite());
    // Without a known table: the RANSAC plane gives the same category.
    const SpreadDetection r = detect_spread(c.frame);
    EXPECT_EQ(r.status, SpreadStatus::Ok) << r.message;
    EXPECT_EQ(r.category, sc->category);
    EXPECT_NEAR(std::abs(r.table.normal.z()), 1, 1e-3);
  }
}

TEST(DetectSpread, SaysWhatIsWrongWithTheScene) {
  sim::SceneDescription base = task::spread_test_set()[0].scene;
  {  // nothing on the table
    sim::SceneDescription s = base;
    s.garments.clear();
    const SpreadDetection d = detect_spread(capture(s).frame, known_table());
    EXPECT_EQ(d.status, SpreadStatus::NoGarment) << d.message;
    EXPECT_TRUE(d.category.empty());
  }
  {  // two garments
    sim::SceneDescription s = base;
    s.garments[0].position = {0.0, -0.2};
    s.garments.push_back(s.garments[0]);
    s.garments[1].name = "second";
    s.garments[1].position = {0.0, 0.25};
    const SpreadDetection d = detect_spread(capture(s).frame, known_table());
    EXPECT_EQ(d.status, SpreadStatus::SeveralGarments) << d.message;
  }
  {  // cut by the image border
    sim::SceneDescription s = base;
    s.garments[0].position = {0.0, 0.55};
    const SpreadDetection d = detect_spread(capture(s).frame, known_table());
    EXPECT_EQ(d.status, SpreadStatus::CutByBorder) << d.message;
  }
  {  // no table: the points fill a cube (no plane for RANSAC)
    sim::KinectCapture c = capture(base);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> U(-0.5F, 0.5F);
    for (auto& p : c.frame.cloud.xyz())
      if (p.allFinite()) p = Eigen::Vector3f(U(rng), U(rng), U(rng));
    const SpreadDetection d = detect_spread(c.frame);
    EXPECT_EQ(d.status, SpreadStatus::NoTable) << d.message;
  }
  {  // a round blob matches no template
    sim::SceneDescription s = base;
    s.garments.clear();
    sim::SceneObject ball{"ball",
                          "cylinder",
                          {sim::CylinderShape{{0, 0, 0}, {0, 0, 0.02}, 0.15}},
                          sim::Texture::solid({200, 200, 200})};
    s.objects.push_back(ball);
    SpreadDetectorOptions o = known_table();
    o.max_match_distance = 0.5;
    const SpreadDetection d = detect_spread(capture(s).frame, o);
    EXPECT_TRUE(d.status == SpreadStatus::NoMatch || d.status == SpreadStatus::BadOutline)
        << to_string(d.status) << ": " << d.message;
    EXPECT_TRUE(d.category.empty());
  }
  {  // models need a successful detection
    SpreadDetection none;
    EXPECT_INVALID(initial_models(none), "status is 'no_table'");
  }
  {  // frames the detector cannot use
    Frame f = capture(base).frame;
    f.color = ColorImage();
    EXPECT_INVALID(detect_spread(f, known_table()), "colour image");
    SpreadDetectorOptions o = known_table();
    o.segmentation.scale = 0;
    EXPECT_INVALID(detect_spread(capture(base).frame, o), "scale");
  }
}
